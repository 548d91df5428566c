//! What one script call (or world handler) may spend: VM instructions, pattern-matching steps
//! (`patterns`) and the run's wall-clock deadline, held once and charged by the
//! instruction hook and the pattern functions alike.

use std::cell::{Cell, RefCell};
use std::time::{Duration, Instant};

/// Marks an instruction-limit error in Lua's message.
pub(crate) const INSTRUCTION_LIMIT: &str = "instruction limit";
/// Marks a wall-clock-limit error in Lua's message.
pub(crate) const WALL_CLOCK_LIMIT: &str = "wall-clock limit";

/// Why a call must stop.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Stop {
    Instructions,
    WallClock(Duration),
}

impl Stop {
    /// The error text, without a position.
    pub(crate) fn text(self) -> String {
        match self {
            Stop::Instructions => {
                format!("the script ran past the {INSTRUCTION_LIMIT} (an endless loop?)")
            }
            Stop::WallClock(limit) => format!(
                "the run took longer than its {WALL_CLOCK_LIMIT} of {} s (an endless loop?)",
                limit.as_secs_f64()
            ),
        }
    }

    /// The error text after the innermost script's (or handler's) `chunk:line:`.
    pub(crate) fn message(self, lua: &mlua::Lua) -> String {
        match super::script_position(lua) {
            Some((chunk, line)) => format!("{chunk}:{line}: {}", self.text()),
            None => self.text(),
        }
    }
}

#[derive(Debug, Default)]
pub(crate) struct Budget {
    /// Instructions (or pattern steps) left in this call.
    left: Cell<i64>,
    /// When the run must end, and the limit it came from (for the message).
    deadline: Cell<Option<(Instant, Duration)>>,
    /// The first stop's message in this call, raised again past `pcall` and `coroutine.resume`.
    stopped: RefCell<Option<String>>,
}

impl Budget {
    /// A new call gets `instructions`.
    pub(crate) fn reset(&self, instructions: u64) {
        self.left.set(instructions.min(i64::MAX as u64) as i64);
        self.stopped.replace(None);
    }

    pub(crate) fn set_deadline(&self, deadline: Option<(Instant, Duration)>) {
        self.deadline.set(deadline);
    }

    /// Takes `cost`; the clock is read when the count crosses a multiple of 1024, so that
    /// pattern steps (a few nanoseconds each) do not pay for it each time.
    pub(crate) fn charge(&self, cost: i64) -> Result<(), Stop> {
        let before = self.left.get();
        let left = before.saturating_sub(cost);
        self.left.set(left);
        if left < 0 {
            return Err(Stop::Instructions);
        }
        if before >> 10 != left >> 10 {
            self.check_clock()?;
        }
        Ok(())
    }

    /// Whether the run's deadline has passed.
    pub(crate) fn check_clock(&self) -> Result<(), Stop> {
        match self.deadline.get() {
            Some((at, limit)) if Instant::now() >= at => Err(Stop::WallClock(limit)),
            _ => Ok(()),
        }
    }

    /// Keeps the first stop's message of the call.
    pub(crate) fn record(&self, message: &str) {
        let mut stopped = self.stopped.borrow_mut();
        if stopped.is_none() {
            *stopped = Some(message.to_string());
        }
    }

    /// The stop's message when the call is out of budget or time (for `pcall`'s wrapper).
    pub(crate) fn stopped(&self) -> Option<String> {
        let out = self.left.get() < 0 || self.check_clock().is_err();
        if !out {
            return None;
        }
        let recorded = self.stopped.borrow().clone();
        recorded.or_else(|| {
            let stop = self.check_clock().err().unwrap_or(Stop::Instructions);
            Some(stop.text())
        })
    }
}
