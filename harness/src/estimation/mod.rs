//! Estimation: vehicle-file parameters fitted to measured data on the bench's own closed
//! loop. The engine `fit` and `diagnose` both use.
//!
//! - [`parameters`]: which vehicle-file numbers, with bounds, and the vehicle with new values.
//! - [`problem`]: the residuals of a play-back against a recording (multiple shooting over
//!   8 s windows, blocked folds, noise-weighted signals).
//! - [`lm`]: Levenberg-Marquardt with bounds and scaling.
//! - [`covariance`]: intervals, correlations and collinearity from the Jacobian.

pub mod covariance;
pub mod lm;
pub mod parameters;
pub mod problem;

/// Why an estimate could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EstimationError {
    /// A parameter the problem cannot use: not a number of the vehicle file, bounds that do
    /// not hold its start, text that is not a number.
    #[error("{0}")]
    Parameter(String),
    /// The vehicle file with the parameters' values is not a valid vehicle.
    #[error("{0}")]
    Vehicle(String),
    /// The model diverged at these values.
    #[error("the model diverged: {0}")]
    Diverged(String),
    /// The solver could not go on.
    #[error("{0}")]
    Solver(String),
    /// The recording cannot carry the estimate (too short for its folds).
    #[error("{0}")]
    Data(String),
}
