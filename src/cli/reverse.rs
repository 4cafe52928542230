//! `magswim reverse`: reverse the field during the run and report whether, how fast and how
//! completely the swimming direction follows.
use super::{DesignArgs, count, design_label, finish};
use crate::error::InputError;
use crate::sim::{ReversalProtocol, Simulator};
use crate::study::reverse::reverse;
use anyhow::{Result, bail};
use clap::Args;

#[derive(Debug, Args)]
pub struct ReverseArgs {
    #[command(flatten)]
    pub common: DesignArgs,
    /// Cycle at whose start the field is reversed (0-based; at least 1).
    #[arg(long, default_value_t = 3, allow_negative_numbers = true, value_parser = count(1, 1000))]
    pub at_cycle: usize,
    /// Total cycles (default: twice --at-cycle, and --turn-cycles + 1 more for a turn-over).
    #[arg(long, allow_negative_numbers = true, value_parser = count(2, 2000))]
    pub cycles: Option<usize>,
    /// How the field reverses the swimmer: reverse the protocol on the fly, or align the field
    /// with the film's net moment for a period, turn it over in the next and resume (the
    /// paper's anguilliform protocol).
    #[arg(long, value_enum, default_value = "on-the-fly")]
    pub protocol: ReversalProtocol,
    /// Periods the field takes to turn over (--protocol turn-over; default 1). A film that cannot
    /// follow a turn in one period may follow a slower one.
    #[arg(long, allow_negative_numbers = true, value_parser = count(1, 100))]
    pub turn_cycles: Option<usize>,
}

pub fn run(args: &ReverseArgs) -> Result<()> {
    if args.turn_cycles.is_some() && args.protocol != ReversalProtocol::TurnOver {
        bail!(InputError::invalid(
            "--turn-cycles",
            "applies to --protocol turn-over only"
        ));
    }
    let turn_cycles = args.turn_cycles.unwrap_or(1);
    let turn = if args.protocol == ReversalProtocol::TurnOver {
        turn_cycles + 1
    } else {
        0
    };
    let cycles = args.cycles.unwrap_or(2 * args.at_cycle + turn);
    if cycles <= args.at_cycle || cycles > 2000 {
        bail!(InputError::range(
            "--cycles",
            cycles as f64,
            "integer in (--at-cycle, 2000]"
        ));
    }
    let (design, model) = args.common.load()?;
    let r = reverse(
        &model,
        &design,
        (args.at_cycle, cycles),
        (args.protocol, turn_cycles),
        model.thresholds().floppy_blpc,
        crate::numerics::parallel::all_threads(),
    )?;
    let mut summary = serde_json::to_value(&r)?;
    summary["design"] = design_label(&args.common.design).into();
    summary["model"] = model.name().into();
    finish(None, &summary, args.common.json, || {
        let (Some(before), Some(after), Some(completeness)) =
            (r.before_blpc, r.after_blpc, r.completeness)
        else {
            // The run ended (self-contact, divergence) before a cycle on each side was done.
            return format!(
                "{} on the {}: the run ended in {} before a cycle on each side of the reversal at \
                 cycle {} was complete (per-cycle blpc {:?})",
                design.name,
                model.name(),
                r.status,
                r.at_cycle,
                r.per_cycle_blpc
            );
        };
        format!(
            "{} on the {}: blpc {:.4} before the reversal at cycle {}, {:.4} after; {} (completeness {:.2}{})",
            design.name,
            model.name(),
            before,
            r.at_cycle,
            after,
            if r.reverses {
                "reverses"
            } else {
                "does not reverse"
            },
            completeness,
            r.cycles_to_reverse
                .map_or(String::new(), |c| format!(", within 10 % after {c} cycles"))
        )
    })
}
