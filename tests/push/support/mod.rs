//! Helpers for the push/bundles/core CLI tests: the real `lfc` binary, a real `lfc core serve`
//! child process on a free loopback port, and bundles written with lf-model.
#![allow(dead_code)]

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::Duration;

/// `lfc` with a clean environment: no core, token or config from the developer's machine.
pub fn lfc(home: &Path) -> Command {
    let mut command = Command::new(env!("CARGO_BIN_EXE_lfc-under-test"));
    command
        .env_remove("LFC_CORE")
        .env_remove("LFC_TOKEN")
        .env("HOME", home)
        .env("XDG_CONFIG_HOME", home.join("config"))
        .env("XDG_DATA_HOME", home.join("data"))
        .env("NO_COLOR", "1")
        .current_dir(home)
        .stdin(Stdio::null());
    command
}

pub struct Run {
    pub code: i32,
    pub stdout: String,
    pub stderr: String,
}

pub fn run(command: &mut Command) -> Run {
    let Output {
        status,
        stdout,
        stderr,
    } = command.output().expect("lfc runs");
    Run {
        code: status.code().unwrap_or(-1),
        stdout: String::from_utf8_lossy(&stdout).into_owned(),
        stderr: String::from_utf8_lossy(&stderr).into_owned(),
    }
}

/// A `lfc core serve` child process; killed (SIGKILL) when dropped.
pub struct CoreProcess {
    pub child: Child,
    pub url: String,
    pub addr: std::net::SocketAddr,
    pub log: std::sync::Arc<std::sync::Mutex<Vec<String>>>,
}

impl CoreProcess {
    pub fn start(home: &Path, data: &Path, extra: &[&str]) -> CoreProcess {
        Self::start_on(home, data, "127.0.0.1:0", extra)
    }

    pub fn start_on(home: &Path, data: &Path, listen: &str, extra: &[&str]) -> CoreProcess {
        let mut child = lfc(home)
            .args(["core", "serve", "--listen", listen, "--data"])
            .arg(data)
            .args(extra)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .expect("lfc core serve starts");
        let stderr = child.stderr.take().expect("stderr is piped");
        let (tx, rx) = std::sync::mpsc::channel();
        let log = std::sync::Arc::new(std::sync::Mutex::new(Vec::new()));
        let sink = std::sync::Arc::clone(&log);
        std::thread::spawn(move || {
            let mut sent = false;
            for line in BufReader::new(stderr).lines().map_while(Result::ok) {
                if !sent {
                    if let Some(rest) = line.split("listening on ").nth(1) {
                        let url = rest.split_whitespace().next().unwrap_or_default();
                        let _ = tx.send(url.to_owned());
                        sent = true;
                    }
                }
                sink.lock().unwrap().push(line);
            }
        });
        let url = match rx.recv_timeout(Duration::from_secs(20)) {
            Ok(url) => url,
            Err(_) => {
                let _ = child.kill();
                let _ = child.wait();
                panic!(
                    "the core did not start: {:?}",
                    log.lock().unwrap().join("\n")
                );
            }
        };
        let addr = url
            .rsplit("//")
            .next()
            .and_then(|authority| authority.parse().ok())
            .expect("the url holds ip:port");
        CoreProcess {
            child,
            url,
            addr,
            log,
        }
    }

    /// `kill -9`.
    pub fn kill(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }

    pub fn log(&self) -> String {
        self.log.lock().unwrap().join("\n")
    }
}

impl Drop for CoreProcess {
    fn drop(&mut self) {
        self.kill();
    }
}

pub use lf_test_support::padded_bundle as bundle_bytes;

/// Write a `.bundle` into `dir` and return its path.
pub fn bundle_file(
    dir: &Path,
    name: &str,
    version: &str,
    dependencies: &[&str],
    machines: &[(&str, &[&str])],
) -> PathBuf {
    let path = dir.join(format!("{name}-{version}.bundle"));
    std::fs::write(
        &path,
        bundle_bytes(name, version, dependencies, machines, 0),
    )
    .unwrap();
    path
}
