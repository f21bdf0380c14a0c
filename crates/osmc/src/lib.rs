//! # osmc: optimal sliding mode control and the SDRE baseline
//!
//! The controllers of the paper for cooperating arms of any layout (state
//! `x = [q; q_dot]`, `2 n` states, `n` inputs, eqs 53-54; the layout comes
//! from the robot, [`Layout`]), behind one [`Controller`] interface that a
//! simulator and a real-time drive loop call once per control step. The
//! algorithm is written once, generic over the joint and state dimensions:
//! the Scout (two 3-DOF arms) runs it at fixed sizes ([`Osmc`], [`Sdre`]),
//! any other layout at dynamic sizes ([`DynOsmc`], [`DynSdre`]):
//!
//! - [`Osmc`]: the optimal sliding mode controller, eqs (3), (14)-(17) with the
//!   correction gain of eqs (18)-(24), (31) ([`correction_gain`]);
//! - [`Sdre`]: the SDRE baseline `u = u_ff - R^-1 B^T K x_tilde + u_add`;
//! - [`AnyLayout`]: either law with its sizes chosen by the robot's layout
//!   (fixed on the Scout, dynamic otherwise), stepped at dynamic sizes.
//!
//! Both take their Riccati gain from a selectable [`GainSource`] (exact SDRE
//! every step, the power series approximation of eqs 32-38, or a frozen gain),
//! designed for the continuous-time loop of the paper or, [`Design`], for the
//! zero-order hold of a sampled loop (the DARE of the discretised SDC pair),
//! compensate gravity, the non-linear friction of eq (41) and the payload
//! (eqs 40-46) through `u_add` (eq 51), and clip the torque to the motor
//! envelope of eq (52), flagging the clipped joints. A controller owns its
//! workspace: a step allocates nothing. Settings ([`Settings`]) default to the
//! paper's Table IV and are validated with errors naming the setting.
#![allow(non_snake_case)]

pub mod any_layout;
mod control_step;
pub mod controller;
pub mod correction_gain;
pub mod dims;
pub mod discrete_gain;
pub mod error;
pub mod gain;
pub mod nominal;
pub mod osmc_law;
mod product;
pub mod sdre_law;
pub mod settings;
mod spd_inverse;

pub use any_layout::{AnyLayout, Law, Sizes};
pub use controller::{
    Controller, DynReference, DynState, DynStepOutput, Joints, Output, Reference, ReferenceOf,
    State, StateOf, StepOutput, ARMS, DOF, STATES,
};
pub use error::ControlError;
pub use osmc_law::{DynOsmc, Osmc, OsmcDiagnostics, OsmcDiagnosticsOf, OsmcOf};
pub use scout_dyn::Layout;
pub use sdre_law::{DynSdre, Sdre, SdreOf};
pub use settings::{
    Design, DynSettings, GainSource, GainSourceOf, Horizon, PsaForm, PsaFormOf, SdreBaseline,
    Settings, SettingsOf, Switching, UncertaintyBounds, UncertaintyBoundsOf,
};
