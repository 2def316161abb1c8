//! # convo-models — vehicle models turned into motion-signature sets, exactly
//!
//! The paper's "standard non-real-time stability and control analysis
//! software" side (section *Creating Motion Signatures*): a linear vehicle at
//! a trim point, held as a continuous-time state-space model
//!
//! ```text
//! ẋ = A x + B u,    y = C x + D u
//! ```
//!
//! becomes one motion signature (step response `H`) per present
//! (input, output) pair, sampled *exactly* on the program cycle `dt` for
//! inputs held over each cycle (zero-order hold through the matrix
//! exponential; not numerical integration), as the kernels
//! `w[0] = H(dt) = D + C·Γ`, `w[k] = H((k+1)·dt) − H(k·dt) = C·Φ^k·Γ` of the
//! paper's Eq. (3). By default ([`TailChoice::Auto`]) each pair is held as a
//! short FIR head plus the exact modal tail of the slow modes
//! (`convo_engine::tail`); [`TailChoice::None`] conditions FIR kernels alone.
//!
//! Modules:
//! * [`file`] — model files (JSON or TOML, same keys) and [`read_model_file`];
//! * [`state_space`] — the model and its checks;
//! * [`modes`] — each eigenvalue judged over the kernel horizon: for FIR-only
//!   builds integrators snapped; divergent and undamped modes rejected either way;
//! * [`modal`] — the split of the kernels into FIR heads and an exact modal
//!   tail (ordered real Schur form of `Φ`, chosen by cost), and `build_tail`,
//!   the build that uses it;
//! * [`sampling`] — zero-order hold and exact step-response sampling, pure delays;
//! * [`build`] — [`build_set`]: the set with its provenance (`--tail auto|none`);
//! * [`transfer`] — transfer functions per pair with pure delays;
//! * [`derivatives`] — dimensional stability derivatives (longitudinal and
//!   lateral-directional small-perturbation equations, gust inputs);
//! * [`vehicles`] — example vehicles shipped with convo.

pub mod build;
mod build_tail;
pub mod derivatives;
pub mod error;
pub mod file;
pub mod modal;
pub mod modes;
pub mod sampling;
pub mod state_space;
pub mod syntax;
pub mod transfer;
pub mod vehicles;

pub use build::{build_set, BuildOptions, Built, TailChoice};
pub use derivatives::DerivativeModel;
pub use error::ModelError;
pub use file::{parse_model, parse_state_space, read_model_file, read_state_space_file, Format, Model};
pub use state_space::StateSpace;
pub use transfer::{build_tf_set, TransferFunction, TransferFunctionModel};

/// Builds the set of any model read by [`read_model_file`].
pub fn build_model(model: &Model, opts: &BuildOptions) -> Result<Built, ModelError> {
    match model {
        Model::StateSpace(m) => build_set(m, opts),
        Model::TransferFunctions(m) => build_tf_set(m, opts),
        Model::Derivatives(m) => {
            let ss = m.to_state_space()?;
            let opts = if opts.source.is_empty() {
                BuildOptions { source: format!("stability-derivative model {}", m.origin), ..opts.clone() }
            } else {
                opts.clone()
            };
            build_set(&ss, &opts)
        }
    }
}
