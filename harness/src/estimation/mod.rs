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
