//! The recorder behind `simulate`: runs a scenario's [`Experiment`] period by period — sensors
//! (with the scenario's noise), law, plant — and writes every sample into buffers sized before
//! the loop, then the metrics.

use crate::families::{Experiment, Visit};
use crate::run::{f64_of, Run, Stop};
use crate::sensors::SensorChannels;
use crate::setup::Setup;
use crate::{metrics, ScenarioError, SimResult, Table};
use flex_ctrl::{ControlLaw, NamedTerms};
use flex_dyn::nalgebra::RealField;
use flex_dyn::{Plant, TimeInput};
use std::collections::BTreeMap;

/// The [`Visit`] that runs and records (the `simulate` path).
pub(crate) struct Record<'a> {
    pub setup: &'a Setup,
}

fn row<'a, T: RealField + Copy>(buf: &'a mut Vec<f64>, xs: &[T]) -> &'a [f64] {
    buf.clear();
    buf.extend(xs.iter().map(|x| f64_of(*x)));
    buf
}

impl<T: RealField + Copy> Visit<T> for Record<'_> {
    type Output = Result<SimResult, ScenarioError>;

    fn visit<P, L, const N: usize, const U: usize, const Y: usize>(
        self,
        e: Experiment<T, P, L, N, U, Y>,
    ) -> Self::Output
    where
        P: Plant<T, N, U> + Send + 'static,
        L: ControlLaw<T, U> + Send + 'static,
        L::Sensors: SensorChannels<T> + Send,
        L::State: Send,
    {
        let setup = self.setup;
        let rows = setup.samples();
        let mut r = SimResult {
            t: Vec::with_capacity(rows),
            q: Table::with_capacity(N, rows),
            qd: Table::with_capacity(N, rows),
            u: Table::with_capacity(U, rows),
            tip: Table::with_capacity(Y, rows),
            reference: Table::with_capacity(Y, rows),
            error: Table::with_capacity(Y, rows),
            energy: Vec::with_capacity(rows),
            coordinate_names: e.coordinate_names.clone(),
            ..SimResult::default()
        };
        let mut run = Run::new(e, setup)?;
        let with_input = run.lp.input.active();
        let mut terms: Vec<(&'static str, Table)> = Vec::new();
        let mut buf = Vec::with_capacity(N.max(U).max(Y));
        let mut last: Option<f64> = None;
        let mut stopped: Option<(f64, Stop)> = None;
        for _ in 0..rows {
            let smp = match run.sample(None) {
                Ok(smp) => smp,
                // The sample is not recorded: the run ends at the last recorded one.
                Err(stop) => {
                    stopped = Some((last.unwrap_or(f64_of(run.lp.time_s())), stop));
                    break;
                }
            };
            let tf = f64_of(smp.t);
            r.t.push(tf);
            r.q.push_row(row(&mut buf, run.lp.state.q.as_slice()));
            r.qd.push_row(row(&mut buf, run.lp.state.qd.as_slice()));
            r.u.push_row(row(&mut buf, smp.applied.as_slice()));
            r.tip.push_row(row(&mut buf, smp.y.as_slice()));
            r.reference.push_row(row(&mut buf, smp.yr.as_slice()));
            r.error.push_row(row(&mut buf, smp.e.as_slice()));
            r.energy.push(smp.energy);
            if let Some(out) = &smp.law {
                record_terms(&mut terms, rows, out.unsaturated.as_slice(), &out.terms);
            }
            if with_input {
                let input = smp.input - smp.held;
                record_term(&mut terms, rows, "time_input", input.as_slice());
            }
            last = Some(tf);
            if let Err(stop) = run.advance(&smp.held) {
                stopped = Some((tf, stop));
                break;
            }
        }
        r.diverged = stopped.is_some();
        if let Some((at, stop)) = stopped {
            r.diverged_at = r.t.last().copied().or(Some(at));
            r.diverged_reason = Some(stop.describe());
        }
        r.terms = terms
            .into_iter()
            .map(|(k, v)| (k.to_string(), v))
            .collect::<BTreeMap<_, _>>();
        crate::estimator::lift_estimate(&mut r);
        r.metrics = metrics::compute(
            &r.t,
            &r.error,
            &r.u,
            &r.energy,
            setup.period_s,
            setup.band,
            r.diverged,
        );
        Ok(r)
    }
}

/// Appends one named term (a table per name, created at the first sample).
fn record_term<T: RealField + Copy>(
    terms: &mut Vec<(&'static str, Table)>,
    rows: usize,
    name: &'static str,
    values: &[T],
) {
    match terms.iter_mut().find(|(n, _)| *n == name) {
        Some((_, table)) => table.data.extend(values.iter().map(|x| f64_of(*x))),
        None => {
            let mut table = Table::with_capacity(values.len(), rows);
            table.data.extend(values.iter().map(|x| f64_of(*x)));
            terms.push((name, table));
        }
    }
}

/// Appends the sample's unsaturated torque and the law's terms, one table per name (created
/// at the first sample with room for every row).
fn record_terms<T: RealField + Copy>(
    terms: &mut Vec<(&'static str, Table)>,
    rows: usize,
    unsaturated: &[T],
    law_terms: &impl NamedTerms<T>,
) {
    let mut i = 0;
    let mut push = |name: &'static str, values: &[T]| {
        if terms.len() == i {
            terms.push((name, Table::with_capacity(values.len(), rows)));
        }
        let table = &mut terms[i].1;
        table.data.extend(values.iter().map(|x| f64_of(*x)));
        i += 1;
    };
    push("unsaturated", unsaturated);
    law_terms.for_each_term(&mut push);
}
