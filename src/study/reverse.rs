//! Reversal: at the start of a cycle the field protocol is reversed on the fly
//! ([`crate::design::FieldSpec::reversed`]) or the film is turned over
//! ([`ReversalProtocol::TurnOver`]), and the swimming direction is followed cycle by cycle.
use crate::design::Design;
use crate::numerics::parallel::Par;
use crate::sim::{
    ReversalProtocol, RunOptions, SimError, SimStatus, Simulator, net_moment_direction,
};
use serde::Serialize;

/// What a reversal did.
#[derive(Debug, Clone, Serialize)]
pub struct Reversal {
    pub at_cycle: usize,
    pub per_cycle_blpc: Vec<f64>,
    pub status: SimStatus,
    /// blpc of the last cycle before the switch (none if the run ended before it).
    pub before_blpc: Option<f64>,
    /// blpc of the last cycle (none if the run ended before a cycle after the switch).
    pub after_blpc: Option<f64>,
    /// −after/before: 1 for a complete reversal at the same speed, 0 for a stop, < 0 if the
    /// swimmer kept its direction; none unless both were measured.
    pub completeness: Option<f64>,
    /// The swimmer went the other way at a speed above the floppy threshold.
    pub reverses: bool,
    /// Cycles after the switch until blpc first came within 10 % of its final reversed value.
    pub cycles_to_reverse: Option<usize>,
}

/// Runs `cycles` cycles reversed by `protocol` from cycle `at_cycle` on (0-based; at least one
/// cycle on each side; a turn-over takes the first `turn_cycles` + 1 after it), and reads the
/// reversal off the per-cycle blpc; `floppy_blpc` is the speed below which the swimmer counts
/// as stopped. The run's kernels use `par`. A turn-over needs a net moment to align.
pub fn reverse(
    model: &dyn Simulator,
    design: &Design,
    (at_cycle, cycles): (usize, usize),
    (protocol, turn_cycles): (ReversalProtocol, usize),
    floppy_blpc: f64,
    par: Par,
) -> Result<Reversal, SimError> {
    if protocol == ReversalProtocol::TurnOver && net_moment_direction(design).is_none() {
        return Err(SimError::Setup(
            "--protocol turn-over: the design has no net remanent moment to align with the field"
                .into(),
        ));
    }
    let run = RunOptions {
        cycles,
        reverse_at_cycle: Some(at_cycle),
        reversal: protocol,
        turn_over_cycles: turn_cycles,
        par,
        ..Default::default()
    };
    let out = model.simulate(design, &run)?;
    let b = &out.metrics.per_cycle_blpc;
    let before = at_cycle.checked_sub(1).and_then(|k| b.get(k).copied());
    let after = b.last().copied().filter(|_| b.len() > at_cycle);
    let measured = before.zip(after);
    let completeness = measured.map(|(before, after)| -after / before);
    let reversed = measured
        .filter(|&(before, after)| after.signum() == -before.signum() && after.abs() >= floppy_blpc)
        .map(|(_, after)| after);
    let cycles_to_reverse = reversed.and_then(|after| {
        b.iter()
            .skip(at_cycle)
            .position(|&x| (x - after).abs() <= 0.1 * after.abs())
            .map(|k| k + 1)
    });
    Ok(Reversal {
        at_cycle,
        per_cycle_blpc: b.clone(),
        status: out.status,
        before_blpc: before,
        after_blpc: after,
        completeness,
        reverses: reversed.is_some(),
        cycles_to_reverse,
    })
}
