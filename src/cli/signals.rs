//! Ctrl-C and SIGTERM: the first stops the run after its current step (and a served stream's
//! serving), the second stops at once, after every recording still being written has got its
//! footer.

use super::files::placed_failure;
use super::terminal::tell;
use confine::output::file::{self, Placed};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Condvar, Mutex};

/// Set by the first Ctrl-C or SIGTERM: the run stops after its current step and closes its
/// recording, and a served stream stops serving.
pub static STOP: AtomicBool = AtomicBool::new(false);

/// Wakes whoever waits for [`STOP`] (a served stream waiting for late viewers).
static STOPPED: (Mutex<()>, Condvar) = (Mutex::new(()), Condvar::new());

pub fn on_signal() {
    if !STOP.swap(true, Ordering::SeqCst) {
        tell("stopping after the current step; press Ctrl-C again to stop at once");
        let _guard = STOPPED.0.lock();
        STOPPED.1.notify_all();
        return;
    }
    // The second signal: users expect the process to end now. Every recording still being
    // written gets its footer after its last whole message and goes into place first.
    for placed in file::finish_all_now() {
        match placed {
            Ok(Placed::Complete(path)) => tell(&format!(
                "stopped at once; the recording {} is complete up to the last data written",
                path.display()
            )),
            Ok(Placed::Failed { failure, at }) => tell(&placed_failure(&failure, &at)),
            Err(error) => tell(&format!("error: {error}")),
        }
    }
    std::process::exit(130);
}

/// Blocks until the first Ctrl-C or SIGTERM.
pub fn wait_for_stop() {
    let mut guard = STOPPED.0.lock().unwrap_or_else(|p| p.into_inner());
    while !STOP.load(Ordering::SeqCst) {
        guard = STOPPED.1.wait(guard).unwrap_or_else(|p| p.into_inner());
    }
}
