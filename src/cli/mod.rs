//! The command line: arguments read by clap ([`args`]), checked once into one typed request
//! ([`request`]), and one small module per mode.

mod app;
mod args;
mod bench;
mod compare;
mod files;
mod outputs;
mod recover;
mod reproduce;
mod request;
mod run;
mod scenes;
mod signals;
mod single;
mod space;
mod terminal;

pub use app::main;
