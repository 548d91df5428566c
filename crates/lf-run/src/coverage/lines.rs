//! A script's executable Lua lines: the lines Lua's compiler emitted code for, in the chunk's
//! function and every function nested in it, read from the line info of the chunk's binary
//! dump (Lua 5.3's `ldump.c` format). These are exactly the lines a line hook can report.

use std::collections::{BTreeSet, HashMap};
use std::sync::{Arc, Mutex, OnceLock};

/// The executable lines of the script `code`, computed once per process by `compute`: they
/// depend on the text alone, and the tests of one `lfc test` (and a benchmark's runs) run the
/// same scripts again and again, each run's recorder needing every script's lines (compiling
/// the scripts a run never executes was most of a short run's coverage cost).
pub(crate) fn cached(code: &str, compute: impl FnOnce() -> Vec<u32>) -> Arc<[u32]> {
    static KNOWN: OnceLock<Mutex<HashMap<String, Arc<[u32]>>>> = OnceLock::new();
    let known = KNOWN.get_or_init(Mutex::default);
    if let Some(lines) = known.lock().ok().and_then(|k| k.get(code).cloned()) {
        return lines;
    }
    let lines: Arc<[u32]> = compute().into();
    if let Ok(mut known) = known.lock() {
        known.insert(code.to_string(), lines.clone());
    }
    lines
}

/// The executable lines of `function` (compiled from `code`), 1-based; lines that hold only
/// blanks or a comment in `code` are left out (the chunk's prefix on line 1 and its final
/// `return` on the last line emit code there).
pub(crate) fn executable(function: &mlua::Function, code: &str) -> Vec<u32> {
    let dump = function.dump(false);
    let mut lines = BTreeSet::new();
    if Reader::new(&dump)
        .and_then(|mut r| r.function(&mut lines))
        .is_none()
    {
        return Vec::new();
    }
    let text: Vec<&str> = code.split('\n').collect();
    lines
        .into_iter()
        .filter(|line| {
            let text = text.get(*line as usize - 1).map_or("", |l| l.trim());
            !text.is_empty() && !text.starts_with("--")
        })
        .collect()
}

/// Reads a dump; every read is checked (`None`: not a dump this reader knows).
struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
    int: usize,
    size_t: usize,
    instruction: usize,
    integer: usize,
    number: usize,
}

impl<'a> Reader<'a> {
    /// After the header (signature, version 5.3, sizes, check values, upvalue count).
    fn new(bytes: &'a [u8]) -> Option<Reader<'a>> {
        if bytes.get(..6)? != b"\x1bLua\x53\x00" || bytes.get(6..12)? != b"\x19\x93\r\n\x1a\n" {
            return None;
        }
        let sizes = bytes.get(12..17)?;
        let mut reader = Reader {
            bytes,
            at: 17,
            int: sizes[0] as usize,
            size_t: sizes[1] as usize,
            instruction: sizes[2] as usize,
            integer: sizes[3] as usize,
            number: sizes[4] as usize,
        };
        reader.skip(reader.integer + reader.number + 1)?;
        Some(reader)
    }

    fn skip(&mut self, n: usize) -> Option<()> {
        let end = self.at.checked_add(n)?;
        if end > self.bytes.len() {
            return None;
        }
        self.at = end;
        Some(())
    }

    fn byte(&mut self) -> Option<u8> {
        let b = *self.bytes.get(self.at)?;
        self.at += 1;
        Some(b)
    }

    /// A little-endian unsigned number of `size` bytes (the dump is in the machine's order;
    /// the platforms lfc runs on are little-endian).
    fn unsigned(&mut self, size: usize) -> Option<u64> {
        let bytes = self.bytes.get(self.at..self.at.checked_add(size)?)?;
        self.at += size;
        Some(
            bytes
                .iter()
                .rev()
                .fold(0u64, |n, b| (n << 8) | u64::from(*b)),
        )
    }

    fn int(&mut self) -> Option<i64> {
        let n = self.unsigned(self.int)?;
        let bits = 8 * self.int as u32;
        // Sign-extend.
        Some(((n << (64 - bits)) as i64) >> (64 - bits))
    }

    fn count(&mut self) -> Option<usize> {
        usize::try_from(self.int()?).ok()
    }

    fn string(&mut self) -> Option<()> {
        let mut size = u64::from(self.byte()?);
        if size == 0xFF {
            size = self.unsigned(self.size_t)?;
        }
        if size > 0 {
            self.skip(usize::try_from(size - 1).ok()?)?;
        }
        Some(())
    }

    /// One function prototype; adds the lines of its code and of its nested functions.
    fn function(&mut self, lines: &mut BTreeSet<u32>) -> Option<()> {
        self.string()?; // source
        self.skip(2 * self.int + 3)?; // linedefined, lastlinedefined, params, vararg, stack
        let code = self.count()?;
        self.skip(code.checked_mul(self.instruction)?)?;
        for _ in 0..self.count()? {
            match self.byte()? {
                0 => {}                         // nil
                1 => self.skip(1)?,             // boolean
                3 => self.skip(self.number)?,   // float
                19 => self.skip(self.integer)?, // integer
                4 | 20 => self.string()?,       // short and long strings
                _ => return None,
            }
        }
        let upvalues = self.count()?;
        self.skip(upvalues.checked_mul(2)?)?;
        for _ in 0..self.count()? {
            self.function(lines)?;
        }
        for _ in 0..self.count()? {
            let line = self.int()?;
            lines.insert(u32::try_from(line).ok()?);
        }
        for _ in 0..self.count()? {
            self.string()?;
            self.skip(2 * self.int)?;
        }
        for _ in 0..self.count()? {
            self.string()?;
        }
        Some(())
    }
}

#[cfg(test)]
mod tests {
    use super::executable;

    fn lines_of(code: &str) -> Vec<u32> {
        let lua = mlua::Lua::new();
        let text = format!("local _ENV = ...; {code}");
        let function = lua.load(text).into_function().unwrap();
        executable(&function, code)
    }

    #[test]
    fn lines_with_code_in_nested_functions_count_and_blank_or_comment_lines_do_not() {
        let code = "\nlocal x = 1\n-- a comment\n\nlocal function f(a)\n  return a + 1\nend\nif x then\n  x = f(x)\nelse\n  x = 0\nend\n";
        // `local function f(a)` emits its closure at `end` (line 7), so line 5 has no code.
        assert_eq!(lines_of(code), vec![2, 6, 7, 8, 9, 11, 12]);
    }

    #[test]
    fn a_one_line_script_has_its_line() {
        assert_eq!(lines_of("setResult(1)"), vec![1]);
    }
}
