//! The two outputs of `lfc explore`: a human summary with each violation's trace, and JSON
//! lines (schema in the crate README, "`lfc explore --format json`").

use super::choices::{Alternative, PointKey};
use super::{Dead, Report, Violation};
use crate::trace::{place_fields, seconds};
use serde_json::{json, Value as Json};
use std::fmt::Write;

/// Trace lines shown before the end of a violation's run (marked lines are always shown).
const TAIL: usize = 12;

pub fn human(report: &Report) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "explored `{}`: {} runs, {} distinct states, {} steps, longest run {} s virtual, {:.2} s wall",
        report.machine,
        report.runs,
        report.states,
        report.steps,
        seconds(report.longest_ms),
        report.wall.as_secs_f64()
    );
    match &report.incomplete {
        None => {
            let _ = writeln!(
                out,
                "the search finished: every choice within {} choice points and {} s of virtual time",
                report.depth,
                seconds(report.max_time_ms)
            );
        }
        Some(why) => {
            let _ = writeln!(
                out,
                "the search did not finish: stopped by {why}; {} runs were checked",
                report.runs
            );
        }
    }
    for (i, violation) in report.violations.iter().enumerate() {
        let _ = writeln!(out);
        write_violation(&mut out, i + 1, report.violations.len(), violation);
    }
    if !report.dead.is_empty() {
        let _ = writeln!(out);
        let bound = match &report.incomplete {
            None => "in any explored run",
            Some(_) => "in the runs explored before the search stopped",
        };
        let _ = writeln!(out, "dead logic (never reached {bound}):");
        for dead in &report.dead {
            let _ = writeln!(out, "  warning: {}", describe_dead(dead));
        }
    }
    let _ = writeln!(out);
    let _ = writeln!(
        out,
        "{}",
        match (report.violations.len(), &report.incomplete) {
            (0, None) => "no violations".to_string(),
            (0, Some(_)) => "no violations found so far (the budget ran out)".to_string(),
            (1, _) => "1 violation".to_string(),
            (n, _) => format!("{n} violations"),
        }
    );
    out
}

fn describe_dead(dead: &Dead) -> String {
    let at = dead
        .place
        .as_ref()
        .map(|p| format!("{p}: "))
        .unwrap_or_default();
    match &dead.port {
        None => format!("{at}state `{}` is never activated", dead.state),
        Some(port) => format!("{at}port `{port}` of `{}` is never taken", dead.state),
    }
}

fn write_violation(out: &mut String, n: usize, of: usize, violation: &Violation) {
    let finding = &violation.finding;
    let at = finding
        .place
        .as_ref()
        .map(|p| format!("{p}: "))
        .unwrap_or_default();
    let _ = writeln!(
        out,
        "violation {n} of {of}: {at}{} in `{}` ({} run{})",
        finding.kind.name(),
        finding.state,
        violation.runs,
        if violation.runs == 1 { "" } else { "s" }
    );
    let _ = writeln!(out, "  {}", finding.message);
    let decisions = violation.decisions();
    if decisions.is_empty() {
        let _ = writeln!(out, "  choices: none (the world as written)");
    } else {
        let _ = writeln!(out, "  choices ({}):", decisions.len());
        for decision in decisions {
            let _ = writeln!(out, "    * {}", decision.describe());
        }
    }
    let replay = &violation.replay;
    let _ = writeln!(out, "  trace:");
    let tail_from = replay.trace.len().saturating_sub(TAIL);
    let mut skipped = false;
    for (i, event) in replay.trace.iter().enumerate() {
        let mark = replay.marks.iter().find(|(line, _)| *line == i);
        if i < tail_from && mark.is_none() && i != 0 {
            skipped = true;
            continue;
        }
        if skipped {
            let _ = writeln!(out, "      …");
            skipped = false;
        }
        match mark {
            Some((_, choice)) => {
                let _ = writeln!(out, "    * {event}   <- choice: {choice}");
            }
            None => {
                let _ = writeln!(out, "      {event}");
            }
        }
    }
    for wait in &finding.waits {
        let ports: Vec<String> = wait
            .ports
            .iter()
            .map(|(name, place)| match place {
                Some(place) => format!("`{name}` ({place})"),
                None => format!("`{name}`"),
            })
            .collect();
        let _ = writeln!(
            out,
            "  waiting: `{}` on {}{}",
            wait.state,
            if ports.is_empty() {
                "no ports".to_string()
            } else {
                format!("ports {}", ports.join(", "))
            },
            if wait.operations.is_empty() {
                String::new()
            } else {
                format!("; operations: {}", wait.operations.join(", "))
            }
        );
    }
}

fn alternative_json(alternative: &Alternative) -> Json {
    match alternative {
        Alternative::Reply(reply) => json!({
            "status": reply.outcome.status(),
            "value": reply.outcome.value().to_json(),
            "delay": seconds(reply.delay_ms),
        }),
        Alternative::Stub(end) => json!({
            "port": end.port,
            "after": seconds(end.after_ms),
            "result": end.result.to_json(),
        }),
        Alternative::Event(index, source) => json!({
            "alternative": index.map(|i| i + 1),
            "source": super::choices::describe_source(source),
        }),
    }
}

pub fn violation_json(violation: &Violation) -> Json {
    let finding = &violation.finding;
    let choices: Vec<Json> = violation
        .decisions()
        .iter()
        .map(|d| {
            let mut object = match &d.key {
                PointKey::Call {
                    service,
                    operation,
                    call,
                } => json!({ "point": "call", "service": service, "operation": operation, "call": call }),
                PointKey::Stub { .. } => json!({ "point": "stub" }),
                PointKey::Event { service, event } => {
                    json!({ "point": "event", "service": service, "event": event })
                }
            };
            if let Some(object) = object.as_object_mut() {
                object.insert("state".into(), json!(d.state));
                object.insert("step".into(), json!(d.step));
                object.insert("chosen".into(), alternative_json(&d.chosen));
                object.insert("world".into(), alternative_json(&d.nominal));
            }
            object
        })
        .collect();
    let replay = &violation.replay;
    let trace: Vec<Json> = replay
        .trace
        .iter()
        .enumerate()
        .map(|(i, event)| {
            let mut object = event.to_json();
            if let (Some((_, choice)), Some(object)) = (
                replay.marks.iter().find(|(line, _)| *line == i),
                object.as_object_mut(),
            ) {
                object.insert("choice".into(), json!(choice));
            }
            object
        })
        .collect();
    let waiting: Vec<Json> = finding
        .waits
        .iter()
        .map(|w| {
            json!({
                "state": w.state,
                "ports": w.ports.iter().map(|(name, _)| name).collect::<Vec<_>>(),
                "operations": w.operations,
            })
        })
        .collect();
    let mut object = json!({
        "kind": "violation",
        "violation": finding.kind.name(),
        "message": finding.message,
        "state": finding.state,
        "runs": violation.runs,
        "choices": choices,
        "trace": trace,
        "waiting": waiting,
    });
    if let (Some(place), Some(object)) = (&finding.place, object.as_object_mut()) {
        place_fields(place, object);
    }
    object
}

/// The JSON lines of a report: violations, dead logic, then the `end` totals.
pub fn json_lines(report: &Report) -> Vec<Json> {
    let mut lines: Vec<Json> = report.violations.iter().map(violation_json).collect();
    for dead in &report.dead {
        let mut object = json!({ "kind": "dead", "state": dead.state, "port": dead.port });
        if let (Some(place), Some(object)) = (&dead.place, object.as_object_mut()) {
            place_fields(place, object);
        }
        lines.push(object);
    }
    lines.push(json!({
        "kind": "end",
        "machine": report.machine,
        "runs": report.runs,
        "states": report.states,
        "steps": report.steps,
        "violations": report.violations.len(),
        "dead": report.dead.len(),
        "complete": report.incomplete.is_none(),
        "incomplete": report.incomplete,
        "longest_s": seconds(report.longest_ms),
        "wall_s": report.wall.as_secs_f64(),
        "max_time_s": seconds(report.max_time_ms),
        "depth": report.depth,
    }));
    lines
}
