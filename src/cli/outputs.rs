//! From the request's output flags to the sinks of a recording, with the checks that need the
//! scene: its default file name and the size of its recording.

use super::request::Outputs;
use super::signals::wait_for_stop;
use super::terminal::tell;
use anyhow::{bail, Result};
use confine::output::file;
use confine::output::{Output, SinkSpec};
use confine::scene::clipped;
use std::path::{Component, Path, PathBuf};

/// "1.2 GB" for a message.
fn bytes(n: f64) -> String {
    match n {
        n if n >= 1e9 => format!("{:.1} GB", n / 1e9),
        n if n >= 1e6 => format!("{:.1} MB", n / 1e6),
        n => format!("{:.0} kB", n / 1e3),
    }
}

/// The default recording of a scene: `<name>.rrd` in the working folder, one plain file name
/// (scene names are checked when the scene is read; this holds whatever the name).
fn default_recording(name: &str) -> Result<PathBuf> {
    let file = PathBuf::from(format!("{name}.rrd"));
    let mut components = file.components();
    match (components.next(), components.next()) {
        (Some(Component::Normal(_)), None) => Ok(file),
        _ => bail!(
            "the scene name {:?} does not make a plain file name; pass --save FILE.rrd",
            clipped(name, 100)
        ),
    }
}

/// The sinks the flags ask for; with none, `<default_name>.rrd` in the working directory.
pub fn sinks(outputs: &Outputs, default_name: &str) -> Result<Vec<SinkSpec>> {
    let mut sinks = Vec::new();
    if let Some((path, replace)) = &outputs.save {
        sinks.push(SinkSpec::Save {
            path: path.clone(),
            replace: *replace,
        });
    }
    if let Some(url) = &outputs.connect {
        sinks.push(SinkSpec::Connect(url.clone()));
    }
    if outputs.spawn {
        sinks.push(SinkSpec::Spawn);
    }
    if let Some((bind, port)) = &outputs.serve {
        sinks.push(SinkSpec::Serve {
            bind: bind.clone(),
            port: *port,
            memory_limit: outputs.serve_memory_limit.clone(),
        });
    }
    if let Some((bind, port)) = &outputs.serve_web {
        sinks.push(SinkSpec::ServeWeb {
            bind: bind.clone(),
            port: *port,
            memory_limit: outputs.serve_memory_limit.clone(),
        });
    }
    if sinks.is_empty() {
        // The default file is the simulator's own output, named after the scene: a rerun
        // replaces it. Files named with --save are the user's and are kept unless --force.
        sinks.push(SinkSpec::Save {
            path: default_recording(default_name)?,
            replace: true,
        });
    }
    Ok(sinks)
}

/// Refuses a file (`what`: "recording", "table") of about `estimate` bytes beyond
/// `--max-recording`, or beyond the free space of the folder it goes to.
fn check_fits(outputs: &Outputs, what: &str, path: &Path, estimate: f64) -> Result<()> {
    let (limit, as_given) = &outputs.max_recording;
    if estimate > *limit {
        bail!(
            "the {what} {} would take about {}, more than --max-recording {as_given}; log positions less often (--log-every), shorten the run, or raise the limit",
            path.display(),
            bytes(estimate)
        );
    }
    if let Some(free) = file::free_bytes(path) {
        if estimate > free as f64 {
            bail!(
                "the {what} {} would take about {}, but its folder has {} free; log positions less often (--log-every), shorten the run, or free space",
                path.display(),
                bytes(estimate),
                bytes(free as f64)
            );
        }
    }
    Ok(())
}

/// Refuses a run whose recording would not fit: beyond `--max-recording`, or beyond the free
/// space of the folder it goes to.
pub fn check_recording_size(outputs: &Outputs, sinks: &[SinkSpec], estimate: f64) -> Result<()> {
    for sink in sinks {
        let SinkSpec::Save { path, replace } = sink else {
            continue;
        };
        // A file that cannot be written at all says so first.
        file::check(path, *replace)?;
        check_fits(outputs, "recording", path, estimate)?;
    }
    Ok(())
}

/// The viewer's memory per shown particle and logged frame: about 18 bytes, measured with 6 and
/// 11 frames of 10⁶ particles in the native viewer (docs/speed.md, "Large recordings").
const VIEWER_BYTES_PER_POINT: f64 = 18.0;

/// The viewer memory a recording should stay within: what the browser's viewer can address
/// (WebAssembly's 4 GiB), and more than many laptops have to spare.
const VIEWER_MEMORY: f64 = 4e9;

/// Tells, before a fixed-step run of `steps` steps whose frames (every `log_every` steps and the
/// last) of `shown` particles each would take more of the viewer's memory than
/// [`VIEWER_MEMORY`], how to show it fewer: the subset of `--display-points` that would fit
/// (rounded down to one digit), or fewer frames.
pub fn note_viewer_memory(steps: u64, log_every: u64, shown: usize) {
    let frames = (steps / log_every + 1) as f64;
    let bytes = frames * shown as f64 * VIEWER_BYTES_PER_POINT;
    if bytes <= VIEWER_MEMORY {
        return;
    }
    let fits = (VIEWER_MEMORY / (frames * VIEWER_BYTES_PER_POINT)) as usize;
    let digit = 10usize.pow(fits.max(1).ilog10());
    let advice = if fits >= 1000 {
        format!(
            "--display-points {} would fit it (--table still keeps every particle), as would fewer frames with --log-every",
            fits / digit * digit
        )
    } else {
        "log fewer frames with --log-every".to_string()
    };
    tell(&format!(
        "note: {frames:.0} logged frames of {shown} particles would take about {:.0} GB of a viewer's memory, more than the browser's viewer can hold; {advice}",
        bytes / 1e9
    ));
}

/// Refuses a `--table` that cannot be written, or that would not fit (`frames`: the logged
/// steps of a fixed-step run; unknown in advance for an adaptive one).
pub fn check_table(
    outputs: &Outputs,
    path: &Path,
    replace: bool,
    frames: Option<f64>,
    n: usize,
) -> Result<()> {
    file::check_table(path, replace)?;
    match frames {
        Some(frames) => check_fits(
            outputs,
            "table",
            path,
            file::estimated_table_bytes(frames, n),
        ),
        None => Ok(()),
    }
}

/// A served recording stays available to late viewers until the first Ctrl-C; the stream (and
/// with it the server) lives as long as `output`.
pub fn keep_serving(output: &Output, interrupted: bool) {
    // A Ctrl-C during the run was the one that ends the serving too.
    if interrupted {
        return;
    }
    let served: Vec<&str> = [&output.serving, &output.web_page]
        .into_iter()
        .flatten()
        .map(String::as_str)
        .collect();
    if !served.is_empty() {
        tell(&format!(
            "still serving at {} for late viewers; press Ctrl-C to stop",
            served.join(" and ")
        ));
        wait_for_stop();
    }
}

/// Tells where viewers find a served stream and browsers the web viewer.
pub fn announce_serving(output: &Output) {
    if let Some(url) = &output.serving {
        tell(&format!(
            "serving the recording at {url}; connect with `rerun --connect {url}`"
        ));
    }
    if let Some(page) = &output.web_page {
        tell(&format!("serving the web viewer: open {page} in a browser"));
    }
}
