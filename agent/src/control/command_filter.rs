//! A second-order command filter: turns a signal known only by its samples into a smooth
//! one with first and second derivatives, instead of differencing it.
//!
//! ω_d of (2.18) and its rate need the first two derivatives of the extracted attitude
//! angles, which depend on the neighbours' accelerations that no agent can measure.
//! Command-filtered backstepping (Farrell et al., 2009) passes the angles through
//! ẍ_c = ω_n²(x − x_c) − 2ζω_n ẋ_c and uses x_c, ẋ_c, ẍ_c as the attitude reference.

/// Value, rate and acceleration of the filtered signal.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Filtered {
    pub value: f64,
    pub rate: f64,
    pub acceleration: f64,
}

/// One channel of the filter, integrated with semi-implicit Euler at a fixed step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CommandFilter {
    natural_frequency: f64,
    damping: f64,
    state: Option<Filtered>,
}

impl CommandFilter {
    /// A filter with natural frequency ω_n (rad/s) and damping ζ; ω_n·dt ≲ 0.5 keeps the
    /// discrete filter close to the continuous one.
    pub fn new(natural_frequency: f64, damping: f64) -> Self {
        CommandFilter {
            natural_frequency,
            damping,
            state: None,
        }
    }

    /// Starts the filter at `value`, moving at `rate`, instead of at rest on its first
    /// sample: for a controller that joins a flight already under way (a restarted agent),
    /// from what the vehicle holds.
    pub fn start_at(&mut self, value: f64, rate: f64) {
        self.state = Some(Filtered {
            value,
            rate,
            acceleration: 0.0,
        });
    }

    /// Feeds sample `input` and advances by `dt`; the first sample initialises the filter
    /// at rest on it, so there is no start-up transient.
    pub fn update(&mut self, input: f64, dt: f64) -> Filtered {
        let (wn, zeta) = (self.natural_frequency, self.damping);
        let next = match self.state {
            None => Filtered {
                value: input,
                rate: 0.0,
                acceleration: 0.0,
            },
            Some(s) => {
                let acceleration = wn * wn * (input - s.value) - 2.0 * zeta * wn * s.rate;
                let rate = s.rate + dt * acceleration;
                Filtered {
                    value: s.value + dt * rate,
                    rate,
                    acceleration,
                }
            }
        };
        self.state = Some(next);
        next
    }
}

#[cfg(test)]
mod tests;
