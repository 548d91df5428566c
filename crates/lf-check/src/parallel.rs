//! Work spread over the machine's cores with scoped threads, results in input order, and
//! frees that can wait.

use std::sync::mpsc::{self, Sender};
use std::sync::{Mutex, OnceLock};

/// `items.map(f)` on up to `available_parallelism` threads; output order equals input order.
pub fn map<T: Sync, R: Send>(items: &[T], f: impl Fn(&T) -> R + Sync) -> Vec<R> {
    let threads = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1)
        .min(items.len().max(1));
    if threads <= 1 || items.len() < 2 {
        return items.iter().map(f).collect();
    }
    // Interleaved chunks balance files of different sizes without a shared queue.
    let f = &f;
    let mut slots: Vec<Option<R>> = Vec::with_capacity(items.len());
    slots.resize_with(items.len(), || None);
    std::thread::scope(|scope| {
        let handles: Vec<_> = (0..threads)
            .map(|worker| {
                scope.spawn(move || {
                    items
                        .iter()
                        .enumerate()
                        .skip(worker)
                        .step_by(threads)
                        .map(|(index, item)| (index, f(item)))
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        for handle in handles {
            match handle.join() {
                Ok(results) => {
                    for (index, result) in results {
                        slots[index] = Some(result);
                    }
                }
                Err(panic) => std::panic::resume_unwind(panic),
            }
        }
    });
    slots.into_iter().flatten().collect()
}

/// Drops `value` on a background thread. An editor replaces a file's analysis on every
/// keystroke, and freeing the old one (its semantic model is hundreds of thousands of small
/// allocations for a large file) took a tenth of the time between the edit and its
/// diagnostics. Dropped at once if the thread cannot be started.
pub fn drop_later<T: Send + 'static>(value: T) {
    type Garbage = Box<dyn Send>;
    static BIN: OnceLock<Option<Mutex<Sender<Garbage>>>> = OnceLock::new();
    let bin = BIN.get_or_init(|| {
        let (sender, receiver) = mpsc::channel::<Garbage>();
        std::thread::Builder::new()
            .name("lfc-drop".into())
            .spawn(move || receiver.into_iter().for_each(drop))
            .ok()
            .map(|_| Mutex::new(sender))
    });
    let garbage: Garbage = Box::new(value);
    if let Some(bin) = bin {
        let sender = bin.lock().unwrap_or_else(|p| p.into_inner());
        if let Err(mpsc::SendError(garbage)) = sender.send(garbage) {
            drop(garbage);
        }
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn dropped_later_is_dropped() {
        struct Flag(std::sync::mpsc::Sender<()>);
        impl Drop for Flag {
            fn drop(&mut self) {
                let _ = self.0.send(());
            }
        }
        let (sender, receiver) = std::sync::mpsc::channel();
        super::drop_later(Flag(sender));
        let waited = receiver.recv_timeout(std::time::Duration::from_secs(10));
        assert!(waited.is_ok(), "the value was never dropped");
    }

    #[test]
    fn keeps_order() {
        let items: Vec<u32> = (0..1000).collect();
        assert_eq!(
            super::map(&items, |x| x * 2),
            items.iter().map(|x| x * 2).collect::<Vec<_>>()
        );
        assert!(super::map(&[] as &[u32], |x| *x).is_empty());
    }
}
