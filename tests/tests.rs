//! Integration tests, one binary: each module below is a group of tests.

mod common;

/// The layout is the architecture: layers, no import circles, faces, file lengths.
mod architecture;

/// Every scene of the paper runs by name and by path; recordings verify and read back with the
/// right entities, counts and positions inside Ω.
mod cli;
/// Live streaming to a real Rerun listener, and a clear error when nobody listens.
mod connect;
/// Wall contact states and events against the physics; energy-rise warnings.
mod contact;
/// `--display-points`: the viewer's fixed subset of a large run, point for point the table's.
mod display;
/// The event-driven reference against closed forms through attach, sliding and detach.
mod events;
/// Faults that must not lose data or run silently wrong: full disks, killed runs, two runs on
/// one file, failing sinks, closed output, touching walls, runs that could never finish.
mod faults;
/// The plane's behaviour held fixed bit for bit.
mod fingerprint;
/// Mutated scene files through parser, validator and placement: an error or a scene, no panic.
mod fuzz_scenes;
/// Geometry of every scene's domain, checked as properties on random points.
mod geometry;
/// Convergence orders of the integrators, in the interior and sliding along the wall.
mod integrators;
/// The class of models: every law, field and species table against the direct sum and its
/// derivatives, the fast summations, equilibria against potential theory, the scene keys.
mod laws;
/// Every integrator, force summation and θ, `--compare`, `bench`, recordings = library runs.
mod modes;
/// The dynamics with noise against exact statistics, and its modes through the binary.
mod noise;
/// The dynamics: walls are never crossed, the energy decays at the paper's Δt.
mod physics;
/// `confine reproduce --quick`: every experiment of Section 4, its recordings and its table.
mod reproduce;
/// The tree code against the direct sum, and a run at n = 10⁵.
mod scale;
/// Scenes in space through the binary: runs, recordings, slabs and refusals.
mod space;
/// `--table`: full-precision data for pandas, polars and pyarrow, equal to the library's run.
mod table;
/// Against the theory: a closed-form solution through a contact, the penalty approximation
/// theorem, energy decay and tangential detachment in every scene, reproducibility.
mod verification;
/// `--serve-web`: the web viewer served with the run's stream, drawn by a real browser.
mod web;
