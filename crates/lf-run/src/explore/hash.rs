//! The visited-state hash: everything in a snapshot that decides how the run goes on.
//!
//! Left out: what only the trace or the coverage depends on (the events already read, the
//! states ever active), so that two runs differing only in those are explored once.

use crate::engine::{Instance, Snapshot};
use crate::value::Value;
use crate::world::{Outcome, Reply};
use std::hash::{Hash, Hasher};

pub fn of(snapshot: &Snapshot) -> u64 {
    let mut hasher = std::collections::hash_map::DefaultHasher::new();
    snapshot.step.hash(&mut hasher);
    for (key, count) in &snapshot.calls {
        key.hash(&mut hasher);
        count.hash(&mut hasher);
    }
    for instance in &snapshot.instances {
        instance_hash(instance, &mut hasher);
    }
    snapshot.properties_met.hash(&mut hasher);
    snapshot.event_variants.hash(&mut hasher);
    hasher.finish()
}

fn instance_hash(instance: &Instance, h: &mut impl Hasher) {
    instance.active.hash(h);
    if !instance.active
        && instance.left_through.is_none()
        && instance.variable.is_nil()
        && instance.result.is_nil()
        && instance.globals.is_empty()
        && instance.operations.is_empty()
    {
        // An instance that never ran (most of a large program) hashes as one bit.
        return;
    }
    instance.activated_step.hash(h);
    instance.entered.hash(h);
    value(&instance.parameter, h);
    value(&instance.result, h);
    value(&instance.variable, h);
    instance.left_through.hash(h);
    instance.joined.hash(h);
    for operation in &instance.operations {
        operation.service.hash(h);
        operation.operation.hash(h);
        value(&operation.request, h);
        operation.reply_step.hash(h);
        reply(&operation.reply, h);
    }
    if let Some((at, end)) = &instance.stub {
        at.hash(h);
        end.port.hash(h);
        value(&end.result, h);
    }
    for (name, v) in &instance.globals {
        name.hash(h);
        value(v, h);
    }
}

fn reply(reply: &Reply, h: &mut impl Hasher) {
    reply.delay_ms.hash(h);
    matches!(reply.outcome, Outcome::Success(_)).hash(h);
    value(reply.outcome.value(), h);
}

/// Equal values hash equally: struct fields in any order (as `Value`'s equality), `0.0` as `-0.0`.
fn value(v: &Value, h: &mut impl Hasher) {
    match v {
        Value::Nil => 0u8.hash(h),
        Value::Bool(b) => {
            1u8.hash(h);
            b.hash(h);
        }
        Value::Number(n) => {
            2u8.hash(h);
            let n = if *n == 0.0 { 0.0 } else { *n };
            n.to_bits().hash(h);
        }
        Value::String(s) => {
            3u8.hash(h);
            s.hash(h);
        }
        Value::Array(items) => {
            4u8.hash(h);
            items.len().hash(h);
            for item in items {
                value(item, h);
            }
        }
        Value::Struct(fields) => {
            5u8.hash(h);
            let mut sorted: Vec<&(String, Value)> = fields.iter().collect();
            sorted.sort_by(|a, b| a.0.cmp(&b.0));
            for (name, v) in sorted {
                name.hash(h);
                value(v, h);
            }
        }
    }
}
