//! `blade_dynamics`: a turbine blade with an under-platform friction damper on a rotating
//! bladed disc, after the paper in `shared/paper/` ("Dynamics of a Turbine Blade with an
//! Under-Platform Damper Considering the Bladed Disc's Rotation").
//!
//! Data flow: [`config`] (typed, validated parameters) -> [`model`] (the physics, pure) ->
//! [`integrator`] (event-located RK4) -> [`session`] (one run, its step and history) ->
//! [`session::Sink`]s: [`summary`], [`output`] (CSV), [`analysis`], [`bag`] (with [`msg`], the
//! message layouts) -> shells: the `blade_sim` command-line tool and the ROS 2 node ([`node`],
//! binary `blade_node`). The dependency rule and its test: `docs/ARCHITECTURE.md`.

pub mod analysis;
pub mod bag;
pub mod config;
pub mod integrator;
pub mod model;
pub mod msg;
pub mod node;
pub mod output;
pub mod report;
pub mod session;
pub mod summary;
pub mod topics;
