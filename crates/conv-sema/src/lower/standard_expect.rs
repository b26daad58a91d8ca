//! Expectations on the standard verdicts' values: `safety_factor.start >=
//! 5.4`, `sag.carry <= 2 %`, `take_up.travel <= 1.5 m`, `motor.rms_torque <=
//! 1800 N*m`. Each is one number of the run (the value its standard verdict
//! judges), so it is written without an aggregate; the names are
//! `schema::STANDARD_VALUES`, and an expectation on a value the scenario
//! cannot give (no rated strength, no idler pitch, a fixed take-up) is an
//! error here rather than a verdict that cannot be judged.

use super::Cx;
use crate::codes;
use crate::scenario::{Belt, BeltElement, StandardValue};
use crate::schema;
use crate::suggest;
use conv_syntax::ast::Ident;
use conv_syntax::{Diagnostic, Span};

/// What the lowering knows of the scenario when it reads a standard value.
pub(super) struct StandardContext<'a> {
    pub belt: Option<&'a Belt>,
    /// The take-up's type (`gravity`, `fixed`), when there is one.
    pub take_up_type: Option<&'static str>,
    /// Whether the programme has a stop (for `stop.*`).
    pub has_stop: bool,
    /// Whether that stop is a `stop brake` (for `stop.brake_heat`).
    pub has_brake: bool,
    /// Whether that stop is a `stop ramp` (for `stop.ramp_error`).
    pub has_ramp: bool,
}

impl Cx<'_> {
    /// The standard value `owner.name` names, with its unit, or a diagnostic
    /// (with a did-you-mean) when it names none or the scenario cannot give
    /// it. `None` also when `owner` is not a standard owner at all and
    /// `other_owner` says what it is instead (a probe or drive written
    /// without its aggregate).
    pub(super) fn standard_value(
        &mut self,
        owner: &Ident,
        name: &Ident,
        span: Span,
        other_owner: bool,
        cx: &StandardContext,
    ) -> Option<(StandardValue, &'static str)> {
        if other_owner || !schema::STANDARD_OWNERS.contains(&owner.name.as_str()) {
            let message = if other_owner {
                format!(
                    "`{}.{}` is a recorded series: an expectation on it needs an aggregate",
                    owner.name, name.name
                )
            } else {
                format!("`{}` is not a standard verdict's value", owner.name)
            };
            let mut d =
                Diagnostic::error(codes::EXPECT_FORM, message).with_primary(span, "no aggregate");
            d = if other_owner {
                d.with_help(format!(
                    "write e.g. `max({}.{})`; only the standard verdicts' values ({}) are compared without one",
                    owner.name,
                    name.name,
                    standard_names()
                ))
            } else {
                match suggest::closest(&owner.name, schema::STANDARD_OWNERS.iter().copied()) {
                    Some(c) => d
                        .with_help(format!("did you mean `{c}`?"))
                        .with_fix(format!("replace with `{c}`"), owner.span, c),
                    None => d.with_help(format!(
                        "a series needs an aggregate (`max(front.acceleration)`); the standard verdicts' values are {}",
                        standard_names()
                    )),
                }
            };
            self.diags.push(d);
            return None;
        }
        if owner.name == "sag" {
            return self.sag_value(name, cx.belt);
        }
        let names: Vec<&str> = schema::STANDARD_VALUES
            .iter()
            .filter(|(o, ..)| *o == owner.name)
            .map(|(_, n, ..)| *n)
            .collect();
        let Some(&(_, _, unit, _)) = schema::STANDARD_VALUES
            .iter()
            .find(|(o, n, ..)| *o == owner.name && *n == name.name)
        else {
            let mut d = Diagnostic::error(
                codes::EXPECT_SIGNAL,
                format!("`{}` has no standard value `{}`", owner.name, name.name),
            )
            .with_primary(name.span, "unknown")
            .with_help(suggest::help_for(&name.name, &names, "value"));
            if let Some(c) = suggest::closest(&name.name, names.iter().copied()) {
                d = d.with_fix(format!("replace with `{c}`"), name.span, c);
            }
            self.diags.push(d);
            return None;
        };
        let value = match (owner.name.as_str(), name.name.as_str()) {
            ("safety_factor", which) => {
                if cx.belt.is_some_and(|b| b.rated_strength.is_none()) {
                    self.not_given(
                        span,
                        format!("`safety_factor.{which}` needs the belt's rated strength"),
                        "give the belt a `class` and a `width`: their strength per width times the width is the rated strength",
                    );
                    return None;
                }
                if which == "start" {
                    StandardValue::SafetyFactorStart
                } else {
                    StandardValue::SafetyFactorSteady
                }
            }
            ("take_up", _) => {
                if cx.take_up_type.is_some_and(|t| t != "gravity") {
                    self.not_given(
                        span,
                        "`take_up.travel` is the travel of a gravity take-up's carriage".into(),
                        "a fixed take-up does not travel",
                    );
                    return None;
                }
                StandardValue::TakeUpTravel
            }
            ("stop", which) => {
                if !cx.has_stop {
                    self.not_given(
                        span,
                        format!("`stop.{which}` is a value of the stop after the start, and the programme has none"),
                        "add a stop after the start: `stop coast { at = end_of_start + 10 s }`",
                    );
                    return None;
                }
                if which == "brake_heat" && !cx.has_brake {
                    self.not_given(
                        span,
                        "`stop.brake_heat` is the heat of a `stop brake`'s brake, and the stop is a coast".into(),
                        "brake the stop: `stop brake { at = ...   torque = ... }`",
                    );
                    return None;
                }
                if which == "ramp_error" && !cx.has_ramp {
                    self.not_given(
                        span,
                        "`stop.ramp_error` is how far the belt strayed from a `stop ramp`'s curve, and the stop is not a ramp".into(),
                        "stop on a ramp: `stop ramp { at = ...   curve = sine   time = ... }`",
                    );
                    return None;
                }
                match which {
                    "at" => StandardValue::StopAt,
                    "time" => StandardValue::StopTime,
                    "ramp_error" => StandardValue::StopRampError,
                    "distance" => StandardValue::StopDistance,
                    "brake_heat" => StandardValue::StopBrakeHeat,
                    _ => StandardValue::StopReverseDistance,
                }
            }
            _ => StandardValue::MotorRmsTorque,
        };
        Some((value, unit))
    }

    /// `sag.SEGMENT`: the segment must exist, have a length (for m') and
    /// idler sets (for the pitch a).
    fn sag_value(
        &mut self,
        name: &Ident,
        belt: Option<&Belt>,
    ) -> Option<(StandardValue, &'static str)> {
        // A belt that failed to lower was reported where it failed.
        let belt = belt?;
        let segments: Vec<(usize, &crate::scenario::Segment)> = belt
            .elements
            .iter()
            .enumerate()
            .filter_map(|(i, e)| match e {
                BeltElement::Segment(s) => Some((i, s)),
                BeltElement::Pulley(_) => None,
            })
            .collect();
        let Some(&(element, segment)) = segments.iter().find(|(_, s)| s.name == name.name) else {
            let names: Vec<&str> = segments.iter().map(|(_, s)| s.name.as_str()).collect();
            let mut d = Diagnostic::error(
                codes::EXPECT_SIGNAL,
                format!(
                    "`sag.{}`: the belt has no segment `{}`",
                    name.name, name.name
                ),
            )
            .with_primary(name.span, "not a segment")
            .with_help(suggest::help_for(&name.name, &names, "segment"));
            if let Some(c) = suggest::closest(&name.name, names.iter().copied()) {
                d = d.with_fix(format!("replace with `{c}`"), name.span, c);
            }
            self.diags.push(d);
            return None;
        };
        if segment.length.is_none() {
            self.not_given(
                name.span,
                format!(
                    "`sag.{}` needs the segment's `length` (for its mass per metre)",
                    name.name
                ),
                "add `length = ... m` to the segment",
            );
            return None;
        }
        if segment.idler_pitch().is_none() {
            self.not_given(
                name.span,
                format!("`sag.{}` needs the segment's idler pitch", name.name),
                "give the segment its idler sets: `idlers { rotating_mass = ... kg  pitch = ... m }`",
            );
            return None;
        }
        let unit = schema::STANDARD_VALUES
            .iter()
            .find(|(o, ..)| *o == "sag")
            .map_or("1", |(_, _, u, _)| *u);
        Some((StandardValue::SagRatio { element }, unit))
    }

    fn not_given(&mut self, span: Span, message: String, help: &str) {
        self.diags.push(
            Diagnostic::error(codes::EXPECT_SIGNAL, message)
                .with_primary(span, "the scenario does not give it")
                .with_help(help.to_string()),
        );
    }
}

/// `safety_factor.start`, `safety_factor.steady`, ... for help texts.
fn standard_names() -> String {
    schema::STANDARD_VALUES
        .iter()
        .map(|(o, n, ..)| format!("`{o}.{n}`"))
        .collect::<Vec<_>>()
        .join(", ")
}
