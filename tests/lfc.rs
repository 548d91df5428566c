//! lfc, as the suites run it: the same `lfc::main` as `crates/lfc/src/main.rs`.

fn main() -> std::process::ExitCode {
    lfc::main()
}
