fn main() -> std::process::ExitCode {
    lfc::main()
}
