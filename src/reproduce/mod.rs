//! `confine reproduce`: every experiment of the paper's Section 4 in one command, from the plan
//! of runs to the table of observations.

mod collect;
mod convergence;
mod dimension;
mod error;
mod figures;
mod measures;
mod observations;
mod plan;
mod report;
mod run;
mod runner;
mod space;

pub use error::ReproduceError;
pub use measures::{annulus_density, other_colour_neighbours, shell_density};
pub use plan::{Options, FLUX_LINE};
pub use report::{Report, Row};
pub use run::run;
