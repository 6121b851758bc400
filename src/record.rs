//! The recorder behind `simulate`: runs a scenario's [`Experiment`] period by period — sensors
//! (with the scenario's noise), law, plant — and writes every sample into buffers sized before
//! the loop, then the metrics.

use crate::families::{Experiment, Visit};
use crate::sensors::{Noise, SensorChannels};
use crate::setup::Setup;
use crate::{metrics, ScenarioError, SimResult, Table};
use flex_ctrl::{ControlLaw, NamedTerms};
use flex_dyn::nalgebra::RealField;
use flex_dyn::Plant;
use std::collections::BTreeMap;

/// The [`Visit`] that runs and records (the `simulate` path).
pub(crate) struct Record<'a> {
    pub setup: &'a Setup,
}

fn f64_of<T: RealField + Copy>(x: T) -> f64 {
    x.to_subset().unwrap_or(f64::NAN)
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
        P: Plant<T, N, U> + 'static,
        L: ControlLaw<T, U> + 'static,
        L::Sensors: SensorChannels<T>,
    {
        use flex_ctrl::trajectory::Trajectory;
        let setup = self.setup;
        let mut noise = match &setup.sensors {
            Some(spec) => Some(Noise::new(spec, L::Sensors::CHANNELS, e.law_kind)?),
            None => None,
        };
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
            coordinate_names: e.coordinate_names,
            ..SimResult::default()
        };
        let mut terms: Vec<(&'static str, Table)> = Vec::new();
        let mut buf = Vec::with_capacity(N.max(U).max(Y));
        let mut lp = e.closed_loop;
        let mut last: Option<f64> = None;
        let mut stopped_at: Option<f64> = None;
        for _ in 0..rows {
            let t = lp.time_s();
            let mut sensors = lp.sensors();
            if let Some(n) = noise.as_mut() {
                n.apply(&mut sensors);
            }
            let out = lp.control(&sensors);
            let y = (e.output)(&lp.plant, &lp.state);
            let yr = e.reference.sample(t).position();
            let err = yr - y;
            let energy = f64_of(lp.plant.total_energy(&lp.state));
            // A sample whose torque, output, reference, error or energy is not finite is not
            // recorded: the run ends there, diverged, at the last recorded sample.
            let ok = out.torque.iter().all(|u| u.is_finite())
                && energy.is_finite()
                && y.iter()
                    .chain(yr.iter())
                    .chain(err.iter())
                    .all(|x| x.is_finite());
            let tf = f64_of(t);
            if !ok {
                stopped_at = Some(last.unwrap_or(tf));
                break;
            }
            r.t.push(tf);
            r.q.push_row(row(&mut buf, lp.state.q.as_slice()));
            r.qd.push_row(row(&mut buf, lp.state.qd.as_slice()));
            r.u.push_row(row(&mut buf, out.torque.as_slice()));
            r.tip.push_row(row(&mut buf, y.as_slice()));
            r.reference.push_row(row(&mut buf, yr.as_slice()));
            r.error.push_row(row(&mut buf, err.as_slice()));
            r.energy.push(energy);
            record_terms(&mut terms, rows, out.unsaturated.as_slice(), &out.terms);
            last = Some(tf);
            if lp.advance(&out.torque).is_err() {
                stopped_at = Some(tf);
                break;
            }
        }
        r.diverged = stopped_at.is_some();
        r.diverged_at = if r.diverged {
            r.t.last().copied().or(stopped_at)
        } else {
            None
        };
        r.terms = terms
            .into_iter()
            .map(|(k, v)| (k.to_string(), v))
            .collect::<BTreeMap<_, _>>();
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
