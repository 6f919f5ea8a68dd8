//! Faults that must neither lose what the user had nor let a run go silently wrong: a full disk,
//! a file size limit, a killed run, a second Ctrl-C, two runs on one file, a viewer that is not
//! there or starts slowly, a closed output, walls that touch or cross far away, runs that could
//! never finish, starts that no step resolves. Each test reproduces a failure the simulator once
//! had, through the binary.

use crate::common::*;
use std::io::Write as _;
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn strings(args: &[&str]) -> Vec<String> {
    args.iter().map(|s| s.to_string()).collect()
}

fn signal(pid: u32, name: &str) {
    let status = Command::new("kill")
        .args([&format!("-{name}"), &pid.to_string()])
        .status()
        .unwrap();
    assert!(status.success(), "kill -{name} {pid}");
}

/// Insists on one clear error: exit status 1, one `error:` line at the start, no panic.
fn one_error(output: &Output, what: &str) -> String {
    let message = text(output);
    assert_eq!(output.status.code(), Some(1), "{what}: {message}");
    assert!(message.starts_with("error: "), "{what}: {message}");
    assert_eq!(message.matches("error:").count(), 1, "{what}: {message}");
    assert!(!message.contains("panicked"), "{what}: {message}");
    message
}

fn rrd_files(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|name| name.contains(".rrd"))
        .collect();
    names.sort();
    names
}

/// The number after `marker` in `message`.
fn number_after(message: &str, marker: &str) -> u64 {
    message
        .split(marker)
        .nth(1)
        .and_then(|rest| {
            rest.split(|c: char| !c.is_ascii_digit())
                .next()
                .and_then(|v| v.parse().ok())
        })
        .unwrap_or_else(|| panic!("no number after {marker:?} in: {message}"))
}

/// Energy every step from 0 to the last, without gaps: the recording holds whole steps.
fn assert_contiguous_steps(recording: &serde_json::Value) -> u64 {
    let steps: Vec<u64> = series(recording, "/energy").iter().map(|s| s.0).collect();
    assert!(!steps.is_empty());
    assert_eq!(steps, (0..steps.len() as u64).collect::<Vec<_>>());
    *steps.last().unwrap()
}

#[test]
fn a_scene_name_cannot_send_the_default_recording_outside_the_working_folder() {
    let dir = scratch("unsafe-name");
    let work = dir.join("work");
    std::fs::create_dir_all(&work).unwrap();
    std::fs::write(dir.join("mine.rrd"), b"the user's own file").unwrap();
    let absolute = std::env::temp_dir().join(format!("confine-absolute-{}", std::process::id()));
    for name in [
        "../mine".to_string(),
        absolute.display().to_string(),
        "a/b".to_string(),
        ".hidden".to_string(),
        String::new(),
    ] {
        std::fs::write(work.join("named.toml"), format!("name = {name:?}\n{DISK}")).unwrap();
        let output = confine(&["--scene", "named.toml", "--quiet"], &work);
        let message = one_error(&output, &name);
        assert!(message.contains("invalid value for name"), "{message}");
    }
    assert_eq!(
        std::fs::read(dir.join("mine.rrd")).unwrap(),
        b"the user's own file"
    );
    assert!(!absolute.with_extension("rrd").exists());
    assert!(rrd_files(&work).is_empty(), "{:?}", rrd_files(&work));
    // A file name that is not a plain scene name makes one, and the recording stays here.
    std::fs::write(work.join("my scene.toml"), DISK).unwrap();
    confine_ok(&["--scene", "my scene.toml", "--quiet"], &work);
    assert_eq!(rrd_files(&work), ["my-scene.rrd"]);
}

#[test]
fn a_live_sink_that_fails_at_the_start_leaves_every_file_as_it_was() {
    let dir = scratch("sink-fails");
    std::fs::write(dir.join("existing.rrd"), b"an earlier run").unwrap();
    let dead = format!("rerun+http://127.0.0.1:{}/proxy", free_port());
    let taken = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let taken = format!("127.0.0.1:{}", taken.local_addr().unwrap().port());
    let disk = ["--scene", "circle-case1", "--n", "20", "--quiet"];
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec!["--connect", &dead, "--save", "existing.rrd", "--force"],
            "no Rerun viewer or server is listening",
        ),
        (
            vec!["--connect", &dead, "--save", "new.rrd"],
            "no Rerun viewer or server is listening",
        ),
        (
            vec!["--serve", &taken, "--save", "existing.rrd", "--force"],
            "cannot serve on",
        ),
        (
            vec!["--serve", &taken, "--save", "new.rrd"],
            "cannot serve on",
        ),
    ];
    for (extra, expected) in cases {
        let mut args = disk.to_vec();
        args.extend(&extra);
        let message = one_error(&confine(&args, &dir), &format!("{extra:?}"));
        assert!(message.contains(expected), "{extra:?}: {message}");
        assert_eq!(
            std::fs::read(dir.join("existing.rrd")).unwrap(),
            b"an earlier run",
            "{extra:?}"
        );
        assert_eq!(rrd_files(&dir), ["existing.rrd"], "{extra:?}");
    }
}

/// A `rerun` for PATH that stands in for the viewer `--spawn` starts: `body` runs with `$port`
/// set from the `--port=` argument; `--version` is answered by the real one.
fn fake_viewer(bin: &Path, body: &str) {
    std::fs::create_dir_all(bin).unwrap();
    let script = format!(
        "#!/bin/sh\nif [ \"$1\" = \"--version\" ]; then exec {real} --version; fi\nfor a in \"$@\"; do case \"$a\" in --port=*) port=\"${{a#--port=}}\";; esac; done\n{body}\n",
        real = rerun_cli().display()
    );
    let path = bin.join("rerun");
    std::fs::write(&path, script).unwrap();
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o755)).unwrap();
}

fn with_path(bin: &Path) -> String {
    format!(
        "{}:{}",
        bin.display(),
        std::env::var("PATH").unwrap_or_default()
    )
}

#[test]
fn spawn_waits_for_a_slow_viewer_reports_a_failing_one_and_streams_to_the_real_one() {
    // --spawn always asks for port 9876, so both cases run here, one after the other.
    assert!(
        std::net::TcpStream::connect("127.0.0.1:9876").is_err(),
        "something already listens on 9876, where --spawn starts its viewer"
    );
    let dir = scratch("spawn");
    let bin = dir.join("bin");
    let received = dir.join("received.rrd");
    let pid_file = dir.join("viewer.pid");
    // A cold start: the viewer listens only after three seconds.
    fake_viewer(
        &bin,
        &format!(
            "echo $$ > {}\nsleep 3\nexec {} --bind 127.0.0.1 --port \"$port\" --save {}",
            pid_file.display(),
            rerun_cli().display(),
            received.display()
        ),
    );
    let spawn = |args: &[&str]| {
        // The viewer inherits the run's standard output and error, as a user's terminal: files
        // here, so that nothing waits for the viewer to close a pipe.
        let (out, err) = (dir.join("spawn.out"), dir.join("spawn.err"));
        let status = Command::new(env!("CARGO_BIN_EXE_confine"))
            .args(args)
            .env("PATH", with_path(&bin))
            .current_dir(&dir)
            .stdout(std::fs::File::create(&out).unwrap())
            .stderr(std::fs::File::create(&err).unwrap())
            .status()
            .unwrap();
        let said = format!(
            "{}{}",
            std::fs::read_to_string(&out).unwrap(),
            std::fs::read_to_string(&err).unwrap()
        );
        (status, said)
    };
    let (status, said) = spawn(&[
        "--scene",
        "circle-case1",
        "--n",
        "80",
        "--t-end",
        "5",
        "--log-every",
        "2",
        "--quiet",
        "--spawn",
    ]);
    assert!(status.success(), "{said}");
    assert!(said.contains("10 rk4 steps"), "{said}");
    // The run has ended once the viewer acknowledged it; the viewer writes what it received to
    // its file on its own time, which on a busy machine can lag behind. Wait until the whole run
    // is there, then stop it.
    let fixed = dir.join("fixed.rrd");
    wait_for_energies(
        &received,
        &fixed,
        11,
        "the slow viewer did not write the run it received",
    );
    // The viewer runs in a session of its own; SIGINT to its group makes it close its file.
    let pid: u32 = std::fs::read_to_string(&pid_file)
        .unwrap()
        .trim()
        .parse()
        .unwrap();
    let group = format!("-{pid}");
    Command::new("kill")
        .args(["-INT", "--", &group])
        .status()
        .unwrap();
    let deadline = Instant::now() + Duration::from_secs(30);
    while Command::new("kill")
        .args(["-0", "--", &group])
        .stderr(Stdio::null())
        .status()
        .unwrap()
        .success()
    {
        assert!(Instant::now() < deadline, "the viewer did not stop");
        std::thread::sleep(Duration::from_millis(50));
    }
    let optimized = Command::new(rerun_cli())
        .args(["rrd", "optimize"])
        .arg(&received)
        .arg("-o")
        .arg(&fixed)
        .output()
        .unwrap();
    assert!(optimized.status.success(), "{}", text(&optimized));
    assert_eq!(series(&read_recording(&fixed), "/energy").len(), 11);

    // A viewer that cannot start: one error, and no file is touched.
    fake_viewer(&bin, "echo 'no display' >&2\nexit 3");
    let (status, message) = spawn(&[
        "--scene",
        "circle-case1",
        "--n",
        "20",
        "--quiet",
        "--spawn",
        "--save",
        "new.rrd",
    ]);
    assert_eq!(status.code(), Some(1), "{message}");
    assert!(
        message.contains(
            "the Rerun viewer started by --spawn exited with status 3 before it listened"
        ),
        "{message}"
    );
    assert!(!message.contains("panicked"), "{message}");
    assert!(!dir.join("new.rrd").exists() && !dir.join("new.rrd.partial").exists());

    // The real viewer, found on PATH, drawing into a virtual display: it gets the whole run,
    // and hands it on to a second viewer that connects to it.
    let display = VirtualDisplay::start();
    let viewer_bin = rerun_cli().parent().unwrap().to_path_buf();
    let (out, err) = (dir.join("real.out"), dir.join("real.err"));
    let status = Command::new(env!("CARGO_BIN_EXE_confine"))
        .args([
            "--scene",
            "circle-case1",
            "--n",
            "80",
            "--t-end",
            "5",
            "--log-every",
            "2",
            "--quiet",
            "--spawn",
        ])
        .env("PATH", with_path(&viewer_bin))
        .env("DISPLAY", &display.name)
        .current_dir(&dir)
        .stdout(std::fs::File::create(&out).unwrap())
        .stderr(std::fs::File::create(&err).unwrap())
        .status()
        .unwrap();
    let _viewer = RealViewer;
    let said = std::fs::read_to_string(&out).unwrap() + &std::fs::read_to_string(&err).unwrap();
    assert!(status.success(), "{said}");
    assert!(said.contains("10 rk4 steps"), "{said}");
    let copy = dir.join("from-viewer.rrd");
    let client = Listener::client("rerun+http://127.0.0.1:9876/proxy", &copy);
    let fixed = dir.join("from-viewer-fixed.rrd");
    wait_for_energies(
        &copy,
        &fixed,
        11,
        "the spawned viewer did not hand on the run",
    );
    drop(client);
}

/// Polls the recording `growing`, which a viewer is still writing, until its readable copy
/// `fixed` (made by `rerun rrd optimize`) holds `count` energies, or fails with `failure` after
/// 90 s.
fn wait_for_energies(growing: &Path, fixed: &Path, count: usize, failure: &str) {
    let deadline = Instant::now() + Duration::from_secs(90);
    loop {
        let complete = Command::new(rerun_cli())
            .args(["rrd", "optimize"])
            .arg(growing)
            .arg("-o")
            .arg(fixed)
            .output()
            .is_ok_and(|o| o.status.success())
            && recording_series_len(fixed, "/energy") == count;
        if complete {
            return;
        }
        assert!(Instant::now() < deadline, "{failure}");
        std::thread::sleep(Duration::from_millis(200));
    }
}

/// An X server without a screen (Xvfb, installed by `scripts/test`) for the native viewer; it
/// stops with the test.
struct VirtualDisplay {
    name: String,
    _server: Running,
}

impl VirtualDisplay {
    fn start() -> VirtualDisplay {
        // Xvfb picks a free display and writes its number to the descriptor it is given.
        let mut command = Command::new("Xvfb");
        command
            .args([
                "-displayfd",
                "1",
                "-screen",
                "0",
                "1280x800x24",
                "-nolisten",
                "tcp",
            ])
            .stdout(Stdio::piped())
            .stderr(Stdio::null());
        let mut server = Running::new(
            command
                .spawn()
                .expect("Xvfb starts (scripts/test installs it)"),
        );
        let mut number = String::new();
        std::io::BufRead::read_line(
            &mut std::io::BufReader::new(server.stdout.take().unwrap()),
            &mut number,
        )
        .unwrap();
        let number = number.trim();
        assert!(number.parse::<u32>().is_ok(), "Xvfb said {number:?}");
        VirtualDisplay {
            name: format!(":{number}"),
            _server: server,
        }
    }
}

/// The viewer `--spawn` started lives in a session of its own: it is ended by its command line.
struct RealViewer;

impl Drop for RealViewer {
    fn drop(&mut self) {
        let _ = Command::new("pkill")
            .args(["-KILL", "-f", "rerun --port=9876 --memory-limit"])
            .status();
    }
}

#[test]
fn a_second_run_on_a_file_being_written_is_refused_and_the_first_completes() {
    let dir = scratch("two-runs");
    // The scene's default file, circle-case1.rrd, written under its partial name meanwhile.
    let (mut first, _) = spawn_confine(&long_run(&[]), &dir);
    let partial = dir.join("circle-case1.rrd.partial");
    wait_for_growth(&partial, 100_000);
    for extra in [
        vec!["--save", "circle-case1.rrd", "--force"],
        vec!["--save", "circle-case1.rrd"],
        vec![],
    ] {
        let mut args = vec!["--scene", "circle-case1", "--n", "20", "--quiet"];
        args.extend(&extra);
        let message = one_error(&confine(&args, &dir), &format!("{extra:?}"));
        assert!(
            message.contains("another run is writing circle-case1.rrd right now"),
            "{extra:?}: {message}"
        );
    }
    signal(first.id(), "INT");
    let status = wait_for_exit(&mut first, Duration::from_secs(60));
    assert_eq!(status.code(), Some(130));
    assert_verifies(&dir.join("circle-case1.rrd"));
    assert_eq!(rrd_files(&dir), ["circle-case1.rrd"]);
}

/// A tmpfs of `size` at `path`, unmounted when dropped: a disk that really fills up.
struct SmallDisk {
    path: PathBuf,
}

impl SmallDisk {
    fn mount(path: &Path, size: &str) -> SmallDisk {
        std::fs::create_dir_all(path).unwrap();
        let output = Command::new("mount")
            .args(["-t", "tmpfs", "-o", &format!("size={size}"), "tmpfs"])
            .arg(path)
            .output()
            .unwrap();
        assert!(
            output.status.success(),
            "mounting a tmpfs for the full-disk test needs root: {}",
            text(&output)
        );
        SmallDisk {
            path: path.to_path_buf(),
        }
    }

    /// Runs the binary with `args`, fills the disk once `growing` has 1 MiB, and insists that
    /// the run then fails: what it said, and the filler to remove.
    fn fill_during(&self, args: &[String], cwd: &Path, growing: &Path) -> (String, PathBuf) {
        let (mut run, lines) = spawn_confine(args, cwd);
        wait_for_growth(growing, 1 << 20);
        let filler = self.fill();
        let status = wait_for_exit(&mut run, Duration::from_secs(120));
        let message: Vec<String> = lines.iter().map(|(_, line)| line).collect();
        let message = message.join("\n");
        assert_eq!(status.code(), Some(1), "{message}");
        (message, filler)
    }

    /// Writes a file until the disk is full.
    fn fill(&self) -> PathBuf {
        let filler = self.path.join("filler");
        let mut file = std::fs::File::create(&filler).unwrap();
        let block = vec![0u8; 1 << 16];
        while file.write_all(&block).is_ok() {}
        filler
    }
}

impl Drop for SmallDisk {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg("-l").arg(&self.path).status();
    }
}

/// What a failed run's message says the file holds: completes it with `confine recover` when it
/// was left partial, then checks it.
fn check_failed_file(message: &str, target: &Path, cwd: &Path) -> u64 {
    let partial = PathBuf::from(format!("{}.partial", target.display()));
    if message.contains(&format!("is complete in {}", target.display())) {
        assert!(!partial.exists());
    } else {
        assert!(
            message.contains(&format!("is kept in {}", partial.display()))
                && message.contains("confine recover"),
            "{message}"
        );
        let out = confine_ok(&["recover", partial.to_str().unwrap()], cwd);
        assert!(out.contains("recovered"), "{out}");
    }
    assert_verifies(target);
    let last = assert_contiguous_steps(&read_recording(target));
    assert!(
        message.contains(&format!("steps 0 to {last}")),
        "the file holds steps 0 to {last}: {message}"
    );
    last
}

#[test]
fn a_full_disk_stops_the_run_at_once_naming_the_cause_and_what_the_file_holds() {
    let dir = scratch("full-disk");
    let disk = SmallDisk::mount(&dir.join("small"), "48m");
    // A run whose recording cannot fit is refused before it starts.
    let big = disk.path.join("big.rrd");
    let message = one_error(
        &confine(
            &[
                "--scene",
                "circle-case1",
                "--log-every",
                "1",
                "--quiet",
                "--save",
                big.to_str().unwrap(),
            ],
            &dir,
        ),
        "too big",
    );
    assert!(
        message.contains("would take about") && message.contains("MB free"),
        "{message}"
    );
    assert!(rrd_files(&disk.path).is_empty());
    // A run that fits when it starts, while something else fills the disk.
    let target = disk.path.join("full.rrd");
    let args = strings(&[
        "--scene",
        "circle-case1",
        "--t-end",
        "400",
        "--log-every",
        "1",
        "--quiet",
        "--save",
        target.to_str().unwrap(),
    ]);
    let (message, filler) = disk.fill_during(
        &args,
        &dir,
        &PathBuf::from(format!("{}.partial", target.display())),
    );
    assert!(
        message.contains("the disk is full") && message.contains("No space left on device"),
        "{message}"
    );
    // Noticed at the step it happened, far from the end of the run (800 steps).
    let failed_at = number_after(&message, "the recording failed at step ");
    assert!(failed_at < 800, "{message}");
    std::fs::remove_file(filler).unwrap();
    let last = check_failed_file(&message, &target, &dir);
    assert!(last <= failed_at, "{last} > {failed_at}");
}

#[test]
fn a_full_disk_under_the_table_stops_the_run_and_keeps_its_whole_frames_for_recover() {
    let dir = scratch("full-disk-table");
    // Room for the table's estimate (800 frames of 3000 rows, about 190 MB) when the run
    // starts, so that it is the filler that fills the disk.
    let disk = SmallDisk::mount(&dir.join("small"), "256m");
    let table = disk.path.join("full.arrow");
    let args = strings(&[
        "--scene",
        "circle-case1",
        "--t-end",
        "400",
        "--log-every",
        "1",
        "--quiet",
        "--save",
        "beside.rrd",
        "--table",
        table.to_str().unwrap(),
    ]);
    let partial = PathBuf::from(format!("{}.partial", table.display()));
    let (message, filler) = disk.fill_during(&args, &dir, &partial);
    assert!(
        message.contains(&format!(
            "writing {} failed: the disk is full",
            table.display()
        )),
        "{message}"
    );
    assert!(
        message.contains(&format!(
            "is kept in {}; free space, then run `confine recover {}`",
            partial.display(),
            partial.display()
        )),
        "{message}"
    );
    // The recording beside it is complete up to the failure.
    assert_verifies(&dir.join("beside.rrd"));
    // The message says how far the table got; that is what recover gives back.
    let last = number_after(&message, "the table, steps 0 to ");
    std::fs::remove_file(filler).unwrap();
    let said = confine_ok(&["recover", partial.to_str().unwrap()], &dir);
    assert!(!partial.exists(), "{said}");
    // Whole frames of the 3000 particles, at consecutive steps from 0.
    let checked = Command::new(python())
        .arg("-c")
        .arg(format!(
            "import pyarrow.feather as f\nt = f.read_table({:?})\nsteps = sorted(set(t.column('step').to_pylist()))\nprint(t.num_rows == 3000 * len(steps), steps == list(range({})))",
            table.display().to_string(),
            last + 1
        ))
        .output()
        .unwrap();
    assert_eq!(
        String::from_utf8_lossy(&checked.stdout).trim(),
        "True True",
        "{said}"
    );
}

#[test]
fn a_file_size_limit_is_reported_like_a_full_disk_instead_of_killing_the_run() {
    let dir = scratch("file-size-limit");
    let target = dir.join("limited.rrd");
    let mut command = Command::new(env!("CARGO_BIN_EXE_confine"));
    command
        .args([
            "--scene",
            "circle-case1",
            "--t-end",
            "200",
            "--log-every",
            "1",
            "--quiet",
            "--save",
        ])
        .arg(&target)
        .current_dir(&dir);
    // `ulimit -f` of 2 MB for the run only.
    // SAFETY: setrlimit is async-signal-safe and touches no memory of the parent.
    unsafe {
        command.pre_exec(|| {
            let limit = libc::rlimit {
                rlim_cur: 2 << 20,
                rlim_max: 2 << 20,
            };
            if libc::setrlimit(libc::RLIMIT_FSIZE, &limit) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            Ok(())
        });
    }
    let output = command.output().unwrap();
    let message = text(&output);
    assert_eq!(
        output.status.code(),
        Some(1),
        "not an error exit: {message}"
    );
    assert!(message.contains("ulimit -f"), "{message}");
    check_failed_file(&message, &target, &dir);
}

#[test]
fn a_second_ctrl_c_ends_the_run_at_once_with_a_complete_recording() {
    let dir = scratch("second-ctrl-c");
    let target = dir.join("twice.rrd");
    // Steps of about a second (2 × 10⁵ particles by the tree code): the second Ctrl-C arrives
    // while the first waits for the step to end.
    let args = strings(&[
        "--scene",
        "disk-large",
        "--n",
        "200000",
        "--quiet",
        "--save",
        target.to_str().unwrap(),
    ]);
    let (mut run, lines) = spawn_confine(&args, &dir);
    // Past the static data and the positions of step 0.
    wait_for_growth(
        &PathBuf::from(format!("{}.partial", target.display())),
        1_600_000,
    );
    signal(run.id(), "INT");
    let (_, first) = lines
        .iter()
        .find(|(_, line)| line.contains("stopping after the current step"))
        .expect("the first Ctrl-C is acknowledged");
    assert!(first.contains("Ctrl-C again"), "{first}");
    signal(run.id(), "INT");
    let status = wait_for_exit(&mut run, Duration::from_secs(30));
    let rest: Vec<String> = lines.try_iter().map(|(_, line)| line).collect();
    assert_eq!(status.code(), Some(130), "{rest:?}");
    assert!(
        rest.iter().any(|line| line.contains("stopped at once")
            && line.contains(target.to_str().unwrap())),
        "{rest:?}"
    );
    assert_verifies(&target);
    assert_eq!(rrd_files(&dir), ["twice.rrd"]);
    assert_eq!(frames(&read_recording(&target))[0].1.len(), 200_000);
}

#[test]
fn a_killed_run_keeps_the_old_file_and_leaves_a_partial_recording_that_recover_completes() {
    let dir = scratch("killed");
    let target = dir.join("k.rrd");
    let partial = dir.join("k.rrd.partial");
    std::fs::write(&target, b"an earlier run").unwrap();
    let (mut run, _) = spawn_confine(&long_run(&["--save", "k.rrd", "--force"]), &dir);
    wait_for_growth(&partial, 300_000);
    signal(run.id(), "KILL");
    wait_for_exit(&mut run, Duration::from_secs(30));
    assert_eq!(std::fs::read(&target).unwrap(), b"an earlier run");
    // The next run says what is there instead of overwriting it.
    let message = one_error(
        &confine(
            &[
                "--scene",
                "circle-case1",
                "--n",
                "20",
                "--save",
                "k.rrd",
                "--force",
            ],
            &dir,
        ),
        "leftover",
    );
    assert!(
        message
            .contains("k.rrd.partial holds what an earlier run wrote before it stopped unfinished")
            && message.contains("confine recover k.rrd.partial"),
        "{message}"
    );
    // The complete recording goes next to it, and never over a file unless asked for.
    let message = one_error(&confine(&["recover", "k.rrd.partial"], &dir), "exists");
    assert!(
        message.contains("k.rrd already exists; pass --force"),
        "{message}"
    );
    let message = one_error(&confine(&["recover", "k.rrd"], &dir), "not partial");
    assert!(message.contains("does not end in .partial"), "{message}");
    let recovered = dir.join("recovered.rrd");
    std::fs::write(&recovered, b"to be replaced").unwrap();
    let out = confine_ok(
        &[
            "recover",
            "k.rrd.partial",
            "--save",
            "recovered.rrd",
            "--force",
        ],
        &dir,
    );
    assert!(
        out.contains("recovered") && out.contains("into recovered.rrd"),
        "{out}"
    );
    assert!(!partial.exists());
    assert_eq!(std::fs::read(&target).unwrap(), b"an earlier run");
    assert_verifies(&recovered);
    let recording = read_recording(&recovered);
    let last = assert_contiguous_steps(&recording);
    assert!(out.contains(&format!("steps 0 to {last}")), "{out}");
    let frames = frames(&recording);
    assert!(frames.len() >= 2 && frames.iter().all(|f| f.1.len() == 600));
    assert!(frames.iter().all(|f| f.0 % 5 == 0 && f.0 <= last));
    // The next run to k.rrd may go ahead now.
    confine_ok(
        &[
            "--scene",
            "circle-case1",
            "--n",
            "20",
            "--quiet",
            "--save",
            "k.rrd",
            "--force",
        ],
        &dir,
    );
    assert_verifies(&target);
    // Without a partial file there is nothing to recover.
    let message = one_error(&confine(&["recover", "k.rrd.partial"], &dir), "again");
    assert!(
        message.contains("cannot recover k.rrd.partial"),
        "{message}"
    );
}

#[test]
fn serve_keeps_serving_after_the_run_until_the_first_ctrl_c() {
    let dir = scratch("serve");
    for (mode, extra, entity, values) in [
        ("single", vec!["--save", "served.rrd"], "/energy", 11),
        ("compare", vec!["--compare", "dt=0.5,1"], "/compare/dt_1", 6),
    ] {
        let mut args = strings(&[
            "--scene",
            "channel",
            "--n",
            "30",
            "--t-end",
            "5",
            "--quiet",
            "--serve",
            "127.0.0.1:0",
        ]);
        args.extend(strings(&extra));
        let (mut run, lines) = spawn_confine(&args, &dir);
        let (_, serving) = lines
            .iter()
            .find(|(_, line)| line.contains("still serving at"))
            .unwrap_or_else(|| panic!("{mode}: no serving line"));
        let url = serving
            .split_whitespace()
            .find(|w| w.starts_with("rerun+http://"))
            .unwrap()
            .to_string();
        let port: u16 = url
            .trim_end_matches("/proxy")
            .rsplit(':')
            .next()
            .unwrap()
            .parse()
            .unwrap();
        assert_ne!(port, 0, "{mode}: {serving}");
        if mode == "single" {
            // A file saved beside the served stream is complete once the run is, while the
            // stream still serves.
            assert_verifies(&dir.join("served.rrd"));
        }
        // A viewer that joins after the run gets all of it.
        let late = dir.join(format!("late-{mode}.rrd"));
        let client = Listener::client(&url, &late);
        let copy = dir.join(format!("late-{mode}-copy.rrd"));
        let deadline = Instant::now() + Duration::from_secs(90);
        loop {
            let got = Command::new(rerun_cli())
                .args(["rrd", "optimize"])
                .arg(&late)
                .arg("-o")
                .arg(&copy)
                .output()
                .is_ok_and(|o| o.status.success())
                && recording_series_len(&copy, entity) == values;
            if got {
                break;
            }
            assert!(
                Instant::now() < deadline,
                "{mode}: the late viewer got nothing"
            );
            std::thread::sleep(Duration::from_millis(200));
        }
        drop(client);
        // The first Ctrl-C ends the serving.
        signal(run.id(), "INT");
        let status = wait_for_exit(&mut run, Duration::from_secs(20));
        assert!(status.success(), "{mode}: {status}");
    }
}

/// Values of a series in a recording, 0 when the file cannot be read (yet).
fn recording_series_len(path: &Path, entity: &str) -> usize {
    let output = Command::new(python())
        .arg(repo().join("tests/support/read_rrd.py"))
        .arg(path)
        .output()
        .unwrap();
    if !output.status.success() {
        return 0;
    }
    let recording: serde_json::Value = serde_json::from_slice(&output.stdout).unwrap();
    recording["series"][entity]
        .as_array()
        .map_or(0, |values| values.len())
}

#[test]
fn a_closed_or_full_standard_output_is_an_error_not_a_panic() {
    let dir = scratch("stdout");
    let full = || Stdio::from(std::fs::File::create("/dev/full").unwrap());
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    for (stdout, cause) in [
        (full(), "No space left on device"),
        (Stdio::from(writer), "Broken pipe"),
    ] {
        let output = Command::new(env!("CARGO_BIN_EXE_confine"))
            .arg("--list-scenes")
            .stdout(stdout)
            .output()
            .unwrap();
        let message = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(1), "{message}");
        assert!(
            message.starts_with("error: cannot write to standard output")
                && message.contains(cause),
            "{message}"
        );
    }
    // A run whose summary cannot be printed has still finished its recording.
    let output = Command::new(env!("CARGO_BIN_EXE_confine"))
        .args(["--scene", "channel", "--n", "20", "--t-end", "1", "--quiet"])
        .args(["--save", "out.rrd"])
        .current_dir(&dir)
        .stdout(full())
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&output.stderr).contains("cannot write to standard output"));
    assert_verifies(&dir.join("out.rrd"));
}

#[test]
fn walls_that_cross_far_away_or_touch_are_refused_with_the_place() {
    let dir = scratch("walls");
    let grid = "[initial]\nkind = \"grid\"\nmin = [-0.5, 0.2]\nmax = [0.5, 0.9]";
    let points =
        "[initial]\nkind = \"points\"\npositions = [[-0.5, 0.1], [-0.5, -0.1], [0.3, 0.5]]";
    let cases = [
        (
            // The upper wall of a channel sinks by 0.05 per unit length: it meets the lower one
            // at x₁ = 23, far beyond the drawn part of the walls.
            "converging",
            disk_with(
                "[[boundary]]\nshape = \"path\"\nstart = [-1.0, 0.0]\nedges = [{ line_to = [1.0, 0.0] }]\nends = \"infinite\"\nrole = \"wall\"\ninterior = \"left\"\n[[boundary]]\nshape = \"path\"\nstart = [-1.0, 1.2]\nedges = [{ line_to = [1.0, 1.1] }]\nends = \"infinite\"\nrole = \"wall\"\ninterior = \"right\"",
                grid, 3),
            "boundary #1 crosses boundary #2 at (23.000000, 0.000000)",
        ),
        (
            // A figure eight: two round lobes through the origin with one tangent there.
            "figure-eight",
            disk_with(
                "[[boundary]]\nshape = \"path\"\nstart = [0.0, 0.0]\nedges = [{ arc_to = [-2.0, 0.0], center = [-1.0, 0.0], ccw = true }, { arc_to = [0.0, 0.0], center = [-1.0, 0.0], ccw = true }, { arc_to = [2.0, 0.0], center = [1.0, 0.0], ccw = false }, { arc_to = [0.0, 0.0], center = [1.0, 0.0], ccw = false }]",
                points, 3),
            "boundary #1 touches itself at (0.000000, 0.000000)",
        ),
        (
            "hole-on-the-wall",
            disk_with(
                "[[boundary]]\nshape = \"circle\"\ncenter = [0.0, 0.0]\nradius = 1.0\n[[boundary]]\nshape = \"circle\"\ncenter = [0.75, 0.0]\nradius = 0.25\nrole = \"hole\"",
                points, 3),
            "boundary #1 touches boundary #2 at (1.000000, 0.000000)",
        ),
        (
            "holes-touching",
            disk_with(
                "[[boundary]]\nshape = \"circle\"\ncenter = [0.0, 0.0]\nradius = 1.0\n[[boundary]]\nshape = \"circle\"\ncenter = [-0.3, 0.0]\nradius = 0.2\nrole = \"hole\"\n[[boundary]]\nshape = \"circle\"\ncenter = [0.1, 0.0]\nradius = 0.2\nrole = \"hole\"",
                "[initial]\nkind = \"points\"\npositions = [[0.0, 0.6], [0.0, -0.6], [0.6, 0.0]]", 3),
            "boundary #2 touches boundary #3 at (-0.100000, 0.000000)",
        ),
    ];
    for (name, scene, expected) in cases {
        let path = dir.join(format!("{name}.toml"));
        std::fs::write(&path, scene).unwrap();
        let output = confine(&["--scene", path.to_str().unwrap(), "--quiet"], &dir);
        let message = one_error(&output, name);
        assert!(message.contains(expected), "{name}: {message}");
        assert!(!message.contains("outside the domain"), "{name}: {message}");
    }
    assert!(rrd_files(&dir).is_empty());
}

#[test]
fn start_points_on_the_wall_are_admitted_and_count_as_on_it() {
    let dir = scratch("on-the-wall");
    let on = (1.0f64.cos(), 1.0f64.sin());
    let scene = disk_with(
        "[[boundary]]\nshape = \"circle\"\ncenter = [0.0, 0.0]\nradius = 1.0",
        &format!(
            "[initial]\nkind = \"points\"\npositions = [[1.0, 0.0], [0.0, -1.0], [{:?}, {:?}], [0.0, 0.0]]",
            on.0, on.1
        ),
        4,
    );
    std::fs::write(dir.join("wall.toml"), scene).unwrap();
    confine_ok(
        &[
            "--scene",
            "wall.toml",
            "--quiet",
            "--log-every",
            "1",
            "--save",
            "wall.rrd",
        ],
        &dir,
    );
    let recording = read_recording(&dir.join("wall.rrd"));
    assert_eq!(series(&recording, "/contacts/on_boundary")[0], (0, 3.0));
    let domain_radius = 1.0 + 1e-12;
    for (step, points) in frames(&recording) {
        for p in points {
            assert!(
                p[0].hypot(p[1]) <= domain_radius + 1e-7,
                "step {step}: {p:?}"
            );
        }
    }
}

#[test]
fn runs_that_could_never_finish_are_refused_before_they_start() {
    let dir = scratch("never-finish");
    let disk = ["--scene", "circle-case1", "--n", "20", "--quiet"];
    let cases: Vec<(Vec<&str>, Vec<&str>)> = vec![
        (
            vec!["--dt", "1e-300"],
            vec![
                "in steps of 1e-300 takes 3e303 steps, more than the limit of 10000000",
                "--max-steps",
            ],
        ),
        (
            vec!["--t-end", "1e300"],
            vec!["t_end = 1e300", "takes 2e300 steps"],
        ),
        (
            vec!["--integrator", "adaptive", "--tolerance", "1e-300"],
            vec!["tolerance: 1e-300 is below what the positions can resolve"],
        ),
        (
            vec!["--integrator", "event", "--tolerance", "1e-300"],
            vec!["tolerance: 1e-300 is below what the positions can resolve"],
        ),
        (
            vec!["--integrator", "event", "--tolerance", "0.1"],
            vec![
                "0.1 is too loose for the event-driven reference",
                "at most 0.001",
            ],
        ),
        (
            vec!["--integrator", "event", "--tolerance=-1"],
            vec!["invalid value for tolerance: must be positive, got -1"],
        ),
        (
            vec!["--t-end", "20", "--max-steps", "39"],
            vec!["takes 40 steps, more than the limit of 39"],
        ),
        (
            vec!["--max-recording", "1MB"],
            vec!["would take about", "more than --max-recording 1MB"],
        ),
        (vec!["--max-recording", "lots"], vec!["unknown unit"]),
    ];
    for (extra, expected) in cases {
        let mut args = disk.to_vec();
        args.extend(&extra);
        let message = one_error(&confine(&args, &dir), &format!("{extra:?}"));
        for words in expected {
            assert!(message.contains(words), "{extra:?}: {message}");
        }
        // Numbers stay short: no run of dozens of digits.
        let longest_digits = message
            .split(|c: char| !c.is_ascii_digit())
            .map(str::len)
            .max()
            .unwrap_or(0);
        assert!(longest_digits < 20, "{extra:?}: {message}");
    }
    assert!(rrd_files(&dir).is_empty());
    // Raising the limit lets the run go.
    let mut args = disk.to_vec();
    args.extend(["--t-end", "20", "--max-steps", "40"]);
    assert!(confine_ok(&args, &dir).contains("40 rk4 steps"));
    // An adaptive run cannot be sized in advance; it stops at the limit, its recording kept.
    let mut args = disk.to_vec();
    args.extend([
        "--integrator",
        "adaptive",
        "--max-steps",
        "5",
        "--t-end",
        "1000",
        "--log-every",
        "1",
        "--save",
        "adaptive.rrd",
    ]);
    let message = one_error(&confine(&args, &dir), "adaptive");
    assert!(
        message.contains("the run took 5 steps, the limit") && message.contains("--max-steps"),
        "{message}"
    );
    assert_verifies(&dir.join("adaptive.rrd"));
    assert_eq!(
        assert_contiguous_steps(&read_recording(&dir.join("adaptive.rrd"))),
        5
    );
}

#[test]
fn a_start_no_step_resolves_is_refused_and_a_poorly_resolved_one_is_reported() {
    let dir = scratch("start");
    let close = disk_with(
        "[[boundary]]\nshape = \"circle\"\ncenter = [0.0, 0.0]\nradius = 1.0",
        "[initial]\nkind = \"points\"\npositions = [[0.0, 0.0], [1e-12, 0.0]]",
        2,
    );
    std::fs::write(dir.join("close.toml"), close).unwrap();
    let message = one_error(&confine(&["--scene", "close.toml"], &dir), "close");
    for words in [
        "the first step cannot resolve the start",
        "particles 0 and 1, begins 1.000e-12 apart",
        "no practical Δt resolves this",
        "move the particles apart",
    ] {
        assert!(message.contains(words), "{message}");
    }
    assert!(rrd_files(&dir).is_empty());
    // Fifty particles at the paper's Δt: their first step moves the closest pair by more than
    // half their distance. The run goes on and says so, in the terminal and in the recording.
    let output = confine(
        &[
            "--scene",
            "circle-case2",
            "--n",
            "50",
            "--t-end",
            "1",
            "--quiet",
            "--save",
            "poor.rrd",
        ],
        &dir,
    );
    assert!(output.status.success(), "{}", text(&output));
    let warning = String::from_utf8_lossy(&output.stderr);
    assert!(
        warning.contains("warning: step 0: the first step does not resolve the closest pair")
            && warning.contains("try --dt"),
        "{warning}"
    );
    let events = read_recording(&dir.join("poor.rrd"))["texts"]["/events"].to_string();
    assert!(
        events.contains("does not resolve the closest pair"),
        "{events}"
    );
}

#[test]
fn messages_stay_short_and_say_what_the_input_is() {
    let dir = scratch("messages");
    // A line of forty megabytes is quoted around the problem, not whole; a file of a hundred
    // megabytes is not read at all.
    let long_value = "a".repeat(40 << 20);
    std::fs::write(
        dir.join("long.toml"),
        DISK.replace("n = 20", &format!("n = \"{long_value}\"")),
    )
    .unwrap();
    let message = one_error(&confine(&["--scene", "long.toml"], &dir), "long line");
    assert!(message.len() < 2000, "{} bytes", message.len());
    assert!(
        message.contains("line 3, column 5")
            && message.contains("invalid type: string")
            && message.contains('…'),
        "{message}"
    );
    let mut huge = std::fs::File::create(dir.join("huge.toml")).unwrap();
    huge.write_all(DISK.as_bytes()).unwrap();
    huge.write_all(&vec![b'#'; 100 << 20]).unwrap();
    drop(huge);
    let message = one_error(&confine(&["--scene", "huge.toml"], &dir), "huge file");
    assert!(
        message.contains("huge.toml is larger than 64 MiB"),
        "{message}"
    );
    std::fs::create_dir_all(dir.join("folder.toml")).unwrap();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec!["--scene", "folder.toml"],
            "folder.toml is a folder, not a scene file",
        ),
        (
            vec!["--scene", "/dev/zero"],
            "/dev/zero is a device, not a scene file",
        ),
        (
            vec![
                "--scene",
                "circle-case2",
                "--compare",
                "dt=0.5,3",
                "--track",
                "3",
            ],
            "takes no --track or --arrows",
        ),
        (
            vec![
                "--scene",
                "circle-case2",
                "--compare",
                "dt=0.5,3",
                "--arrows",
            ],
            "takes no --track or --arrows",
        ),
    ];
    for (args, expected) in cases {
        let message = one_error(&confine(&args, &dir), &format!("{args:?}"));
        assert!(message.contains(expected), "{args:?}: {message}");
    }
}
