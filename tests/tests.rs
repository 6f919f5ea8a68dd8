//! Integration tests, one binary: each module below is a group of tests.

mod common;

/// Every scene of the paper runs by name and by path; recordings verify and read back with the
/// right entities, counts and positions inside Ω.
mod cli;
/// Live streaming to a real Rerun listener, and a clear error when nobody listens.
mod connect;
/// Wall contact states and events against the physics; energy-rise warnings.
mod contact;
/// Mutated scene files through parser, validator and placement: an error or a scene, no panic.
mod fuzz_scenes;
/// Geometry of every scene's domain, checked as properties on random points.
mod geometry;
/// Convergence orders of the integrators, in the interior and sliding along the wall.
mod integrators;
/// The dynamics: walls are never crossed, the energy decays at the paper's Δt.
mod physics;
