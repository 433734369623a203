//! The paper's §5 study as data: which three friction coefficients to study
//! ([`cases`]), and the paper's own numbers to set ours beside ([`paper`]).
//! The orchestration itself (running the steps, resuming, writing the report)
//! is the `squeal run` command; the HTML page is [`crate::report::html`].

pub mod cases;
pub mod paper;

pub use cases::{choose_cases, CaseChoice, SweepPoint};
