use crate::common::*;
use std::process::Command;
use std::sync::mpsc;
use std::time::{Duration, Instant};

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

fn stdout_of(child: &mut Running) -> String {
    let mut out = String::new();
    std::io::Read::read_to_string(child.stdout.as_mut().unwrap(), &mut out).unwrap();
    out
}

/// A long run streaming to a fresh listener, with `extra` arguments, returned once the listener
/// has received data: the listener, its URL, the run and its stderr lines.
fn streaming_run(
    dir: &std::path::Path,
    extra: &[String],
) -> (Listener, String, Running, mpsc::Receiver<(Instant, String)>) {
    let port = free_port();
    let received = dir.join("received.rrd");
    let listener = Listener::start(port, &received);
    let url = format!("rerun+http://127.0.0.1:{port}/proxy");
    let mut args = long_run(&["--connect", &url]);
    args.extend(extra.iter().cloned());
    let (child, lines) = spawn_confine(&args, dir);
    wait_for_growth(&received, 100_000);
    (listener, url, child, lines)
}

#[test]
fn a_viewer_that_dies_mid_run_is_reported_once_and_the_saved_file_is_completed() {
    let dir = scratch("viewer-dies-save");
    let file = dir.join("run.rrd");
    let (listener, url, mut child, lines) =
        streaming_run(&dir, &["--save".to_string(), file.display().to_string()]);
    listener.signal("KILL");
    let killed = Instant::now();
    // The loss is noticed within seconds, while the run is still going.
    let (noticed, warning) = lines
        .iter()
        .find(|(_, line)| line.contains("went away"))
        .expect("a warning about the lost viewer");
    assert!(
        noticed.duration_since(killed) < Duration::from_secs(5),
        "noticed after {:?}",
        noticed.duration_since(killed)
    );
    assert!(warning.starts_with("warning:"), "{warning}");
    assert!(
        warning.contains(&url) && warning.contains(file.to_str().unwrap()),
        "{warning}"
    );
    let status = wait_for_exit(&mut child, Duration::from_secs(300));
    let out = stdout_of(&mut child);
    let rest: Vec<String> = lines.try_iter().map(|(_, line)| line).collect();
    assert!(status.success(), "{status}: {out}\n{rest:?}");
    assert!(
        !rest.iter().any(|line| line.contains("went away")),
        "warned twice: {rest:?}"
    );
    assert!(out.contains("6000 rk4 steps"), "{out}");
    // The file holds the whole run, after the loss too, and says when the viewer went away.
    assert_verifies(&file);
    let recording = read_recording(&file);
    assert_eq!(series(&recording, "/energy").len(), 6001);
    let events = recording["texts"]["/events"].to_string();
    assert!(events.contains("went away"), "{events}");
    drop(listener);
}

#[test]
fn a_viewer_that_dies_mid_run_without_save_stops_the_run_with_an_error() {
    let dir = scratch("viewer-dies");
    let (listener, url, mut child, lines) = streaming_run(&dir, &[]);
    listener.signal("KILL");
    let killed = Instant::now();
    let status = wait_for_exit(&mut child, Duration::from_secs(30));
    assert!(
        killed.elapsed() < Duration::from_secs(10),
        "exited {:?} after the viewer died",
        killed.elapsed()
    );
    let message: Vec<String> = lines.iter().map(|(_, line)| line).collect();
    let message = message.join("\n");
    assert_eq!(status.code(), Some(1), "{message}");
    assert!(
        message.starts_with("error:")
            && message.contains(&url)
            && message.contains("went away mid-run")
            && message.contains("--save"),
        "{message}"
    );
    assert!(!message.contains("panicked"), "{message}");
    drop(listener);
}

#[test]
fn a_viewer_that_stops_responding_stops_a_run_without_save_instead_of_hanging_it() {
    let dir = scratch("viewer-stalls");
    let (listener, url, mut child, lines) = streaming_run(&dir, &[]);
    // A stopped process keeps its connection open and takes nothing: only the missing progress
    // shows that it is gone.
    listener.signal("STOP");
    let status = wait_for_exit(&mut child, Duration::from_secs(60));
    let message: Vec<String> = lines.iter().map(|(_, line)| line).collect();
    let message = message.join("\n");
    assert_eq!(status.code(), Some(1), "{message}");
    assert!(
        message.contains(&url) && message.contains("took no data for 10 s"),
        "{message}"
    );
    drop(listener);
}
