use crate::common::*;
use std::net::{TcpListener, TcpStream};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

fn free_port() -> u16 {
    TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

/// A `rerun` process that accepts SDK connections and saves what arrives.
struct Listener {
    child: Child,
}

impl Listener {
    fn start(port: u16, save: &std::path::Path) -> Listener {
        let child = Command::new(rerun_cli())
            .args(["--bind", "127.0.0.1", "--port", &port.to_string(), "--save"])
            .arg(save)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("rerun starts");
        let listener = Listener { child };
        // Wait for the condition "the port accepts connections", with a deadline.
        let deadline = Instant::now() + Duration::from_secs(60);
        while TcpStream::connect(("127.0.0.1", port)).is_err() {
            assert!(Instant::now() < deadline, "rerun never listened on {port}");
            std::thread::sleep(Duration::from_millis(50));
        }
        listener
    }

    /// Stops the listener with SIGINT so it closes its file, and waits for it to exit.
    fn stop(mut self) {
        let _ = Command::new("kill")
            .args(["-INT", &self.child.id().to_string()])
            .status();
        let _ = self.child.wait();
    }
}

impl Drop for Listener {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

#[test]
fn connect_streams_the_run_to_a_real_listener() {
    let dir = scratch("connect");
    let port = free_port();
    let received = dir.join("received.rrd");
    let listener = Listener::start(port, &received);
    let url = format!("rerun+http://127.0.0.1:{port}/proxy");
    let out = confine_ok(
        &[
            "--scene",
            "circle-case1",
            "--n",
            "80",
            "--t-end",
            "5",
            "--log-every",
            "2",
            "--quiet",
            "--connect",
            &url,
        ],
        &dir,
    );
    assert!(out.contains("10 rk4 steps"), "{out}");
    listener.stop();
    // The listener writes no footer; `rrd optimize` turns what it got into a verifiable file.
    let fixed = dir.join("fixed.rrd");
    let status = Command::new(rerun_cli())
        .args(["rrd", "optimize"])
        .arg(&received)
        .arg("-o")
        .arg(&fixed)
        .output()
        .unwrap();
    assert!(status.status.success(), "{}", text(&status));
    assert_verifies(&fixed);
    let recording = read_recording(&fixed);
    assert_eq!(series(&recording, "/energy").len(), 11);
    let frames = frames(&recording);
    assert_eq!(
        frames.iter().map(|f| f.0).collect::<Vec<_>>(),
        vec![0, 2, 4, 6, 8, 10]
    );
    assert!(frames.iter().all(|f| f.1.len() == 80));
}

#[test]
fn connect_to_a_port_where_nothing_listens_fails_fast_and_clearly() {
    let dir = scratch("connect-nobody");
    let port = free_port();
    let url = format!("rerun+http://127.0.0.1:{port}/proxy");
    let started = Instant::now();
    let output = confine(
        &[
            "--scene",
            "channel",
            "--n",
            "20",
            "--t-end",
            "1",
            "--connect",
            &url,
        ],
        &dir,
    );
    let message = text(&output);
    assert!(!output.status.success());
    assert!(
        message.contains("no Rerun viewer or server is listening"),
        "{message}"
    );
    assert!(message.contains(&url), "{message}");
    assert!(
        started.elapsed() < Duration::from_secs(10),
        "took {:?}",
        started.elapsed()
    );
}
