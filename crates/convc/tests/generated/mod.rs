//! Generated scenarios (issue 7, "Invariants and generated scenarios"): a
//! seeded generator of random but physically consistent conveyors, written
//! as `.conv` text and run through the real front end (`convc::check_source`,
//! the path `convc check` and `convc simulate` use) and the simulator, and the
//! invariants every run must satisfy. See docs/validation.md, "Generated
//! scenarios".

#![allow(dead_code)]

pub mod conveyor;
pub mod invariants;
pub mod rng;

use conv_sema::scenario::Scenario;
use conv_sim::SimResult;
use invariants::Violation;

/// The text through the front end and the simulator, as `convc simulate`
/// does it. A checker error or a solver failure is itself a violation:
/// `convc check` says ok only for a scenario `convc simulate` runs.
pub fn run_text(name: &str, text: &str) -> Result<(Scenario, SimResult), Vec<Violation>> {
    let report = convc::check_source(conv_syntax::SourceFile::new(name, None, text));
    let errors: Vec<String> = report
        .diagnostics
        .iter()
        .filter(|d| d.is_error())
        .map(|d| format!("{}: {}", d.code, d.message))
        .collect();
    if !errors.is_empty() {
        return Err(vec![Violation {
            invariant: "check ok",
            detail: format!("the checker rejects the case: {}", errors.join("; ")),
        }]);
    }
    let Some(scenario) = report.scenario else {
        return Err(vec![Violation {
            invariant: "check ok",
            detail: "the checker gave no scenario and no error".into(),
        }]);
    };
    match conv_sim::simulate(&scenario, &mut |_| {}) {
        Ok(result) => Ok((scenario, result)),
        Err(e) => Err(vec![Violation {
            invariant: "check ok => simulate runs",
            detail: format!("`convc check` passes but the simulation fails: {e}"),
        }]),
    }
}

/// Every diagnostic code of the check (warnings included), for reports.
pub fn warning_codes(text: &str) -> Vec<&'static str> {
    let report = convc::check_source(conv_syntax::SourceFile::new("generated.conv", None, text));
    report.diagnostics.iter().map(|d| d.code).collect()
}

/// One generated case, run and judged.
pub struct Outcome {
    pub seed: u64,
    pub text: String,
    pub violations: Vec<Violation>,
    pub result: Option<SimResult>,
}

pub fn run_seed(seed: u64) -> Outcome {
    let conveyor = conveyor::generate(seed);
    let text = conveyor.to_conv();
    let (violations, result) = match run_text(&format!("generated-{seed}.conv"), &text) {
        Err(v) => (v, None),
        Ok((scenario, result)) => {
            // The generator knows the physical lift (idlers are not lifted);
            // where the language cannot say so, the scenario's lift includes
            // them and the physical value is the one to hold the run to.
            let v = invariants::check(&scenario, &result, Some(conveyor.net_lift_force()));
            (v, Some(result))
        }
    };
    let mut violations = violations;
    if let Some(twin) = conveyor.mistuned() {
        violations.extend(refused_as_mistuned(&twin));
    }
    Outcome {
        seed,
        text,
        violations,
        result,
    }
}

/// A further AMT drive with one gear 3 % off the programme drive's
/// designed belt speed must be refused by the checker (`conv_model::runnable`,
/// `conv::model::unsupported`, "the two clutches cannot both lock"), never
/// simulated: the belt has one speed, and at most one clutch could lock.
pub fn refused_as_mistuned(twin: &conveyor::Conveyor) -> Vec<Violation> {
    let text = twin.to_conv();
    let report = convc::check_source(conv_syntax::SourceFile::new("mistuned.conv", None, &text));
    let refused = report.diagnostics.iter().any(|d| {
        d.is_error()
            && d.code == conv_model::runnable::CODE_UNSUPPORTED
            && d.message.contains("cannot both lock")
    });
    if refused {
        return Vec::new();
    }
    let codes: Vec<String> = report
        .diagnostics
        .iter()
        .filter(|d| d.is_error())
        .map(|d| format!("{}: {}", d.code, d.message))
        .collect();
    vec![Violation {
        invariant: "mistuned AMT drive refused",
        detail: format!(
            "the further AMT drive's gear {} is 3 % off the programme drive's designed speed, and the checker says {}",
            twin.further_amt.as_ref().map_or(0, |f| f.mistuned_gear + 1),
            if codes.is_empty() {
                "ok".to_string()
            } else {
                codes.join("; ")
            }
        ),
    }]
}
