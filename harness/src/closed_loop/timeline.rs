//! A case's timeline as the closed loop's stimulus: time-triggered and condition-triggered
//! events that set inputs, ramp them or follow a profile, and move the lever.

use super::driver::DriverState;
use super::{Row, Stimulus};
use crate::case::model::{Action, Input, TimelineEvent, Trigger};

/// An input moving over time: a ramp from the current value, or a profile.
#[derive(Debug, Clone)]
struct Ramp {
    input: Input,
    start_s: f64,
    /// `(time after start, value)` points; a ramp is the two-point profile.
    points: Vec<(f64, f64)>,
}

impl Ramp {
    /// Value at `time_s` and whether the movement is over.
    fn at(&self, time_s: f64) -> (f64, bool) {
        let t = time_s - self.start_s;
        let last = self.points[self.points.len() - 1];
        if t >= last.0 {
            return (last.1, true);
        }
        if t <= self.points[0].0 {
            return (self.points[0].1, false);
        }
        let i = self.points.partition_point(|p| p.0 <= t);
        let (a, b) = (self.points[i - 1], self.points[i]);
        (a.1 + (b.1 - a.1) * (t - a.0) / (b.0 - a.0), false)
    }
}

/// The timeline of one case run.
#[derive(Debug, Clone)]
pub struct Timeline {
    events: Vec<TimelineEvent>,
    /// Per event: not yet, waiting (fires at time), or done.
    due_s: Vec<Option<f64>>,
    done: Vec<bool>,
    ramps: Vec<Ramp>,
}

impl Timeline {
    pub fn new(events: &[TimelineEvent]) -> Self {
        Timeline {
            events: events.to_vec(),
            due_s: events
                .iter()
                .map(|e| match e.trigger {
                    Trigger::At { time_s } => Some(time_s),
                    Trigger::When { .. } => None,
                })
                .collect(),
            done: vec![false; events.len()],
            ramps: Vec::new(),
        }
    }

    /// Evaluates `when` conditions on the latest recorded signals (call once per TCM task).
    pub fn evaluate_conditions(&mut self, time_s: f64, signals: &Row) {
        for (i, e) in self.events.iter().enumerate() {
            if self.done[i] || self.due_s[i].is_some() {
                continue;
            }
            if let Trigger::When { condition, delay_s } = &e.trigger {
                if condition.eval(signals) {
                    self.due_s[i] = Some(time_s + delay_s);
                }
            }
        }
    }

    /// Fires due events and advances ramps at `time_s`.
    pub fn apply(&mut self, time_s: f64, state: &mut DriverState, engine_now_rad_s: f64) {
        for i in 0..self.events.len() {
            if self.done[i] {
                continue;
            }
            let Some(due) = self.due_s[i] else { continue };
            if time_s + 1e-9 < due {
                continue;
            }
            self.done[i] = true;
            match &self.events[i].action {
                Action::Set { input, value } => {
                    self.ramps.retain(|r| r.input != *input);
                    state.set(*input, *value);
                }
                Action::Ramp {
                    input,
                    to,
                    duration_s,
                } => {
                    self.ramps.retain(|r| r.input != *input);
                    let from = state.get(*input, engine_now_rad_s);
                    self.ramps.push(Ramp {
                        input: *input,
                        start_s: due,
                        points: vec![(0.0, from), (*duration_s, *to)],
                    });
                }
                Action::Profile { input, points } => {
                    self.ramps.retain(|r| r.input != *input);
                    self.ramps.push(Ramp {
                        input: *input,
                        start_s: due,
                        points: points.clone(),
                    });
                }
                Action::Lever(p) => state.lever = *p,
                Action::EngineTorqueSource => state.engine_speed_rad_s = None,
                Action::Uds(a) => state.uds = Some(*a),
            }
        }
        self.ramps.retain(|r| {
            // A profile starting later than its trigger holds the input until its first point.
            if time_s - r.start_s < r.points[0].0 {
                return true;
            }
            let (value, done) = r.at(time_s);
            state.set(r.input, value);
            !done
        });
    }
}

impl Stimulus for Timeline {
    fn at_task(&mut self, time_s: f64, latest: Option<&Row>) {
        if let Some(row) = latest {
            self.evaluate_conditions(time_s, row);
        }
    }

    fn apply(
        &mut self,
        _step: usize,
        time_s: f64,
        driver: &mut DriverState,
        engine_now_rad_s: f64,
    ) {
        Timeline::apply(self, time_s, driver, engine_now_rad_s);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::case::model::{Action, InitialState, Input, Prndl, TimelineEvent, Trigger};

    fn state() -> DriverState {
        DriverState::from_initial(&InitialState {
            speed_mps: 0.0,
            gear: 1,
            prndl: Prndl::Drive,
            tft_c: 80.0,
            grade_frac: 0.0,
            throttle_frac: 0.0,
        })
    }

    fn event(action: Action) -> TimelineEvent {
        TimelineEvent {
            trigger: Trigger::At { time_s: 1.0 },
            action,
            location: "test".into(),
        }
    }

    #[test]
    fn a_profile_is_followed_and_then_held() {
        let points = vec![(0.0, 0.1), (1.0, 0.5), (2.0, 0.3)];
        let mut tl = Timeline::new(&[event(Action::Profile {
            input: Input::Throttle,
            points,
        })]);
        let mut d = state();
        let mut at = |t: f64, d: &mut DriverState| {
            tl.apply(t, d, 0.0);
            d.throttle_frac
        };
        assert_eq!(at(0.5, &mut d), 0.0, "not yet triggered");
        assert!((at(1.0, &mut d) - 0.1).abs() < 1e-12);
        assert!((at(1.5, &mut d) - 0.3).abs() < 1e-12);
        assert!((at(2.5, &mut d) - 0.4).abs() < 1e-12);
        assert!((at(9.0, &mut d) - 0.3).abs() < 1e-12, "last value holds");
    }

    #[test]
    fn a_ramp_starts_from_the_current_value() {
        let mut tl = Timeline::new(&[event(Action::Ramp {
            input: Input::Grade,
            to: 0.1,
            duration_s: 2.0,
        })]);
        let mut d = state();
        d.grade_frac = 0.02;
        tl.apply(1.0, &mut d, 0.0);
        tl.apply(2.0, &mut d, 0.0);
        assert!((d.grade_frac - 0.06).abs() < 1e-12);
        tl.apply(5.0, &mut d, 0.0);
        assert!((d.grade_frac - 0.1).abs() < 1e-12);
    }
}
