//! What the energy is made of: the interaction laws V, the species and their table of laws and
//! strengths, and the external fields W. Functions of distances and points only, the same in any
//! dimension; how the pair sums are computed lives in [`crate::physics::pairs`].

mod field;
mod law;
mod table;

pub use field::{Drive, Field, Oscillation, Well};
pub use law::{Law, LawError, COULOMB};
pub use table::{Interaction, PairTerm, TableError};
