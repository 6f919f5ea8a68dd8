//! Names every recording shares.

/// The application id of every recording.
pub const APP_ID: &str = "confine";
/// Where `--connect` goes without a URL.
pub const DEFAULT_CONNECT_URL: &str = "rerun+http://127.0.0.1:9876/proxy";
