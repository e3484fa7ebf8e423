//! The memory layout of every wire type, for readers in other languages: each type's
//! iceoryx2 type name, size and alignment, and each field's name, offset, size and
//! element type, as the compiler laid them out. `swarm wire-layout` prints it as JSON;
//! the Python package checks its ctypes structures against it, so the two cannot drift.
//!
//! The list below is the one declaration of the wire types: it gives each its pinned type
//! name (`swarm.v2.<Type>`, [`WireType::TYPE_NAME`]) and, with the `zero-copy` feature
//! (which the iceoryx2 runtime turns on), implements iceoryx2's `ZeroCopySend` for it,
//! checking at compile time that every field is zero-copy too, as iceoryx2's derive does.
//! Without the feature this crate needs nothing of iceoryx2.
//!
//! The version in the names counts layouts: v2 since `Command` gained the setpoint fields
//! `attitude` and `yaw`, so a program built against v1 fails to open a run's services
//! with a type-name mismatch rather than reading misplaced numbers.

use std::mem::{MaybeUninit, align_of, offset_of, size_of};

use serde::Serialize;

use crate::wire::{
    AgentLinkStats, AppliedCommand, Beacon, Command, CommandFate, CommandKind, Crash, CrashCause,
    FrameHeader, LatencyStats, LeaderLink, LinkCounts, LinkStats, SentCommand, StateDelivery,
    Telemetry, VehicleState, VehicleTruth, WorldEvent, WorldEventKind, WorldStats,
};

/// One wire type as it lies in shared memory.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct TypeLayout {
    /// The iceoryx2 type name a service records, e.g. `swarm.v2.VehicleState`.
    pub type_name: &'static str,
    /// The Rust name, e.g. `VehicleState`.
    pub name: &'static str,
    pub size: usize,
    pub alignment: usize,
    /// In declaration order (`repr(C)` keeps it).
    pub fields: Vec<FieldLayout>,
}

/// One field of a [`TypeLayout`].
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct FieldLayout {
    /// As in Rust; `0` for the integer of a newtype such as `CommandKind`.
    pub name: &'static str,
    pub offset: usize,
    pub size: usize,
    /// `f64`, `u64`, `u32`, or the type name of a nested wire type.
    pub element: &'static str,
    /// Elements: 1, or an array's length.
    pub count: usize,
}

/// A type that travels in shared memory as it lies in memory: `#[repr(C)]`, fixed-size
/// fields, no pointers.
pub trait WireType: Copy + 'static {
    /// The versioned name both ends of a service check, e.g. `swarm.v2.VehicleState`.
    const TYPE_NAME: &'static str;
}

/// What a field holds, for [`FieldLayout::element`] and [`FieldLayout::count`].
trait Element {
    fn name() -> &'static str;
    const COUNT: usize = 1;
}

macro_rules! scalars {
    ($($ty:ident),*) => {
        $(impl Element for $ty {
            fn name() -> &'static str {
                stringify!($ty)
            }
        })*
    };
}

scalars!(f64, u64, u32);

impl<T: Element, const N: usize> Element for [T; N] {
    fn name() -> &'static str {
        T::name()
    }
    const COUNT: usize = N * T::COUNT;
}

fn field<F: Element>(name: &'static str, offset: usize, _: *const F) -> FieldLayout {
    FieldLayout {
        name,
        offset,
        size: size_of::<F>(),
        element: F::name(),
        count: F::COUNT,
    }
}

/// Lists the wire types with their fields; a field left out does not compile (the
/// destructuring names every field), and a wire type left out fails a test below.
macro_rules! layouts {
    ($($ty:ident { $($field:tt),* $(,)? })*) => {
        $(
            impl WireType for $ty {
                const TYPE_NAME: &'static str = concat!("swarm.v2.", stringify!($ty));
            }

            impl Element for $ty {
                fn name() -> &'static str {
                    <$ty as WireType>::TYPE_NAME
                }
            }

            // SAFETY: every wire type is `#[repr(C)]` (a test counts them against this
            // list) and `Copy + 'static`; every field is itself `ZeroCopySend`, which
            // `__is_zero_copy_send` checks at compile time, as iceoryx2's derive does.
            #[cfg(feature = "zero-copy")]
            unsafe impl iceoryx2_bb_elementary_traits::zero_copy_send::ZeroCopySend for $ty {
                unsafe fn type_name() -> &'static str {
                    <$ty as WireType>::TYPE_NAME
                }

                fn __is_zero_copy_send(&self) {
                    use iceoryx2_bb_elementary_traits::zero_copy_send::ZeroCopySend;
                    $(ZeroCopySend::__is_zero_copy_send(&self.$field);)*
                }
            }
        )*

        /// Every wire type, in the order of module `wire`.
        pub fn layouts() -> Vec<TypeLayout> {
            vec![$(
                {
                    #[allow(dead_code)]
                    fn every_field_listed(value: $ty) {
                        let $ty { $($field: _),* } = value;
                    }
                    let uninit = MaybeUninit::<$ty>::uninit();
                    let base = uninit.as_ptr();
                    TypeLayout {
                        type_name: <$ty as Element>::name(),
                        name: stringify!($ty),
                        size: size_of::<$ty>(),
                        alignment: align_of::<$ty>(),
                        fields: vec![$(
                            // SAFETY: only the field's address is taken; nothing is read.
                            field(stringify!($field), offset_of!($ty, $field), unsafe {
                                &raw const (*base).$field
                            })
                        ),*],
                    }
                }
            ),*]
        }
    };
}

layouts! {
    FrameHeader { tick, sim_time_ns, flags }
    VehicleState { position, velocity, attitude, angular_velocity, id, _reserved }
    StateDelivery { sent_ns, state }
    CommandKind { 0 }
    Command { tick, thrust, vector, attitude, yaw, id, kind }
    AppliedCommand { applied_tick, applied_time_ns, command }
    CommandFate { 0 }
    SentCommand { sent_time_ns, due_time_ns, command, fate, _reserved }
    VehicleTruth {
        velocity_disturbance, angular_disturbance, mass_kg, inertia_kg_m2, id, _reserved,
    }
    Telemetry {
        tick, position_error, velocity_error, heading_error, attitude_error, demanded_force,
        force, avoidance, velocity_estimate, velocity_disturbance_estimate,
        angular_disturbance_estimate, inverse_mass_estimate, inverse_inertia_estimate,
        neighbours, id, leader_link,
    }
    LeaderLink { 0 }
    Beacon { tick, sim_time_ns, position, velocity, acceleration, heading, leader, recipient }
    WorldEventKind { 0 }
    WorldEvent { tick, sim_time_ns, kind, agent, value }
    CrashCause { 0 }
    Crash { tick, sim_time_ns, position, speed_m_s, id, cause }
    LatencyStats { count, p50_ns, p99_ns, max_ns }
    LinkCounts { sent, delivered, lost, rate_limited, blackout }
    LinkStats { counts, age }
    AgentLinkStats { vehicle, channel, counts, age_mean_ns, age_max_ns }
    WorldStats {
        ticks, sim_time_ns, wall_time_ns, clock, _reserved, speed, commands_applied,
        commands_rejected, commands_late, commands_missing, commands_missing_late_frame,
        deadline_misses, overruns, lockstep_latency, command_age, frame_lateness, command_link, beacon_link, own_state_link,
        neighbour_state_link, failsafes,
    }
}

mod c_header;

pub use c_header::c_header;

#[cfg(test)]
mod tests;
