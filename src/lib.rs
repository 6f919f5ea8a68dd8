//! Particles confined by impenetrable walls: the projected gradient flow of Kimura, van Meurs
//! and Yang, "Particle dynamics subject to impenetrable boundaries", simulated and recorded for
//! the Rerun viewer.
//!
//! The crate is built in layers, each importing only from the ones below it (ARCHITECTURE.md
//! has the rules, the path of one step through the code, and where to add things):
//!
//! - [`physics`], the core: the domain Ω and its walls ([`physics::geometry`]), the energy and
//!   its pair sums ([`physics::energy`], [`physics::pairs`]), the integrators, contact tracking,
//!   the initial data and the run loop ([`physics::simulation`]), which reports every step to an
//!   [`physics::observer::Observer`]. No Rerun, no command line, no file or terminal I/O.
//! - [`scene`]: scene files, their validation into a [`scene::Scene`] whose physics is a
//!   [`physics::Setup`], the built-in catalogue.
//! - [`output`]: the only code that knows Rerun: recorders, sinks, files that survive faults,
//!   blueprints, and the SVG figures.
//! - [`reproduce`] (the paper's Section 4) and [`bench`] (kernel timings) on top; the
//!   `confine` binary's command line above everything.
//!
//! A domain answers where its wall is:
//!
//! ```
//! use confine::physics::geometry::{BoundaryQuery, Contour, Domain, Role};
//! use confine::physics::Vec2;
//!
//! let disk = Domain::new(vec![(Contour::circle(Vec2::zeros(), 1.0), Role::Outer)]).unwrap();
//! let wall = disk.nearest(Vec2::new(0.3, 0.4));
//! assert!((wall.signed_distance + 0.5).abs() < 1e-15); // half a unit inside
//! assert!((wall.normal - Vec2::new(0.6, 0.8)).norm() < 1e-15); // outward
//! assert!((disk.project(Vec2::new(3.0, 4.0)) - Vec2::new(0.6, 0.8)).norm() < 1e-15);
//! ```
//!
//! and a scene runs to its end with any observer, `()` observing nothing:
//!
//! ```

//! use confine::physics::simulation;
//! use confine::scene::{catalog, Overrides};
//!
//! let scene = catalog::load("circle-case1")
//!     .unwrap()
//!     .into_scene(&Overrides {
//!         n: Some(200),
//!         t_end: Some(5.0),
//!         ..Default::default()
//!     })
//!     .unwrap();
//! let summary = simulation::run(&scene.setup, ()).unwrap();
//! assert_eq!(summary.steps, 10);
//! // The paper's Prop. 3.2: the exact flow never raises E, and Δt = 0.5 keeps it so here.
//! assert!(summary.final_energy < summary.initial_energy);
//! ```

#![warn(missing_docs)]

pub mod bench;
pub mod output;
pub mod physics;
pub mod reproduce;
pub mod scene;
