//! `--serve-web`: the simulator serves Rerun's web viewer with the run's stream, and a real
//! browser (headless Chromium, installed by `scripts/test`) draws the run from it.

use crate::common::{confine, python, repo, scratch, spawn_confine, text, wait_for_exit};
use std::io::{Read, Write};
use std::net::TcpStream;
use std::path::Path;
use std::process::Command;
use std::sync::mpsc::Receiver;
use std::time::{Duration, Instant};

/// The first stderr line that contains `marker`, waiting for it up to `limit`.
fn line_with(lines: &Receiver<(Instant, String)>, marker: &str, limit: Duration) -> String {
    let deadline = Instant::now() + limit;
    loop {
        let left = deadline.saturating_duration_since(Instant::now());
        match lines.recv_timeout(left) {
            Ok((_, line)) if line.contains(marker) => return line,
            Ok(_) => {}
            Err(_) => panic!("no line with {marker:?} within {limit:?}"),
        }
    }
}

/// `GET path` over plain HTTP/1.0: the status line and the body.
fn http_get(host_port: &str, path: &str) -> (String, Vec<u8>) {
    let mut stream = TcpStream::connect(host_port).unwrap();
    stream
        .set_read_timeout(Some(Duration::from_secs(30)))
        .unwrap();
    write!(stream, "GET {path} HTTP/1.0\r\nHost: {host_port}\r\n\r\n").unwrap();
    let mut response = Vec::new();
    stream.read_to_end(&mut response).unwrap();
    let split = response
        .windows(4)
        .position(|w| w == b"\r\n\r\n")
        .expect("an HTTP response");
    let head = String::from_utf8_lossy(&response[..split]).to_string();
    (
        head.lines().next().unwrap_or_default().to_string(),
        response[split + 4..].to_vec(),
    )
}

#[test]
fn serve_web_serves_the_viewer_and_a_real_browser_draws_the_run_from_its_stream() {
    let dir = scratch("serve-web");
    let dir: &Path = dir.as_ref();
    let args: Vec<String> = [
        "--scene",
        "circle-case1",
        "--n",
        "300",
        "--t-end",
        "20",
        "--log-every",
        "10",
        "--quiet",
        "--serve-web",
        "127.0.0.1:0",
        "--save",
        "web.rrd",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    // The guard ends the run on the way out, also when an assertion fails.
    let (mut run, lines) = spawn_confine(&args, dir);
    let announced = line_with(&lines, "serving the web viewer", Duration::from_secs(60));
    let page = announced
        .split_whitespace()
        .find(|w| w.starts_with("http://"))
        .unwrap_or_else(|| panic!("{announced}"))
        .to_string();
    // The page names a real port, and the stream it opens: this machine, a real port.
    let host_port = page
        .trim_start_matches("http://")
        .split('/')
        .next()
        .unwrap()
        .to_string();
    assert!(!host_port.ends_with(":0"), "{page}");
    let stream = page.split("?url=").nth(1).unwrap();
    assert!(
        stream.starts_with("rerun%2Bhttp%3A%2F%2F127.0.0.1%3A") && stream.ends_with("%2Fproxy"),
        "{page}"
    );
    assert!(!stream.contains("%3A0%2F"), "{page}");
    // The run ends and keeps serving.
    line_with(&lines, "still serving at", Duration::from_secs(120));
    // The page and the viewer's Wasm load over HTTP.
    let (status, body) = http_get(&host_port, "/");
    assert!(status.contains("200"), "{status}");
    assert!(
        String::from_utf8_lossy(&body).contains("re_viewer"),
        "the page does not load the viewer"
    );
    let (status, wasm) = http_get(&host_port, "/re_viewer_bg.wasm");
    assert!(status.contains("200"), "{status}");
    assert_eq!(&wasm[..4], b"\0asm", "the viewer's Wasm");
    // A real browser opens the page, connects to the stream and draws the run.
    let shot = dir.join("web.png");
    let browser = Command::new(python())
        .arg(repo().join("tests/support/browser.py"))
        .arg(&page)
        .arg(&shot)
        .arg("240")
        .output()
        .unwrap();
    let report = String::from_utf8_lossy(&browser.stdout).to_string();
    assert!(
        browser.status.success(),
        "the browser did not draw the run: {report}{}",
        String::from_utf8_lossy(&browser.stderr)
    );
    assert!(report.contains("\"title\": \"Rerun Viewer\""), "{report}");
    assert!(shot.is_file());
    // The first Ctrl-C ends the serving.
    let interrupted = Command::new("kill")
        .args(["-INT", &run.id().to_string()])
        .status()
        .unwrap();
    assert!(interrupted.success());
    let status = wait_for_exit(&mut run, Duration::from_secs(20));
    assert!(status.success(), "{status}");
}

#[test]
fn serve_web_on_a_taken_port_fails_before_anything_is_touched() {
    let dir = scratch("serve-web-taken");
    let dir: &Path = dir.as_ref();
    let taken = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let port = taken.local_addr().unwrap().port();
    let output = confine(
        &[
            "--scene",
            "channel",
            "--n",
            "20",
            "--quiet",
            "--serve-web",
            &format!("127.0.0.1:{port}"),
            "--save",
            "never.rrd",
        ],
        dir,
    );
    let said = text(&output);
    assert_eq!(output.status.code(), Some(1), "{said}");
    assert!(
        said.contains(&format!("cannot serve on 127.0.0.1:{port}")),
        "{said}"
    );
    assert_eq!(said.trim().lines().count(), 1, "{said}");
    assert!(!dir.join("never.rrd").exists() && !dir.join("never.rrd.partial").exists());
    let same = confine(&["--serve", "9321", "--serve-web", "9321", "--quiet"], dir);
    assert_eq!(same.status.code(), Some(1));
    assert!(
        text(&same).contains("--serve and --serve-web both ask for port 9321"),
        "{}",
        text(&same)
    );
    let bad = confine(&["--serve-web", "127.0.0.1:http"], dir);
    assert!(
        text(&bad).contains("--serve-web 127.0.0.1:http: \"http\" is not a port number"),
        "{}",
        text(&bad)
    );
}
