//! Model building: from a checked [`Case`](crate::case::Case) to the solvers' models (beam,
//! lattice, coupled), each value checked with the field path in the error.

mod aero;
mod beam;
mod coupled;

pub use aero::{aero_setup, AeroSetup};
pub use beam::beam_model;
pub(crate) use coupled::ae_err;
pub use coupled::{coupled_model, lift_n, reference_area_m2, reference_follows_deformation};

pub(crate) use aero::{atmosphere_of, flow_of, shipped_polar, turbulence_field};
pub(crate) use coupled::{
    check_coupled, freestream, level_gravity, static_settings, trim_settings,
};
