//! RaceCom descriptors (`.op`/`.ev`): requests, replies and event values are checked against
//! the types of copies of the corpus's descriptors in `tests/racecom/`.

mod support;

use lf_run::program::Program;
use lf_run::{End, ErrorKind, Options, Runner, Value, World};
use std::path::Path;
use std::sync::Arc;

const WORLD: &str = "tests/racecom/world.toml";

/// The fixture world (its descriptor folders relative to it) with `extra` tables.
fn world(extra: &str) -> World {
    let base = std::fs::read_to_string(WORLD).expect("fixture world");
    World::parse(Path::new(WORLD), &format!("{base}\n{extra}")).expect("world parses")
}

fn run(machine: &str, extra: &str) -> End {
    let world = world(extra);
    let sources = support::Sources::new(&[machine], &world);
    let program = Program::build("m", &sources).expect("program builds");
    let options = Options {
        max_time_ms: 5_000,
        ..Options::default()
    };
    let mut runner = Runner::new(Arc::new(program), Arc::new(world), Value::Nil, options)
        .expect("runner starts");
    runner.run(&mut |_| {})
}

fn port(end: &End) -> &str {
    match end {
        End::Port { port, .. } => port,
        other => panic!("expected a port, got {other:?}"),
    }
}

/// The error's message, after checking that it is a type mismatch naming the descriptor.
fn mismatch(end: &End, file: &str) -> String {
    let End::Error(error) = end else {
        panic!("expected an error, got {end:?}");
    };
    assert_eq!(error.kind, ErrorKind::TypeMismatch, "{}", error.message);
    let file = Path::new("tests/racecom").join(file);
    assert!(
        error.message.contains(&file.display().to_string()),
        "{}",
        error.message
    );
    error.message.clone()
}

const SET_RESULT: &str = r#"m {
  port done service("learning").operation("SetResult").status == "success"
  entry @{ service("learning").operation("SetResult").call(parameter.request) }@
}"#;

fn set_result(request: &str) -> String {
    SET_RESULT.replace("parameter.request", request)
}

#[test]
fn a_fitting_request_is_sent() {
    let end = run(
        &set_result("{ cost = 1.5, success = true }"),
        "[operations.learning.SetResult]\nsuccess = true\n",
    );
    assert_eq!(port(&end), "done");
}

#[test]
fn a_request_that_does_not_fit_is_an_error_naming_the_field() {
    let end = run(
        &set_result("{ cost = 1.5, success = 'yes' }"),
        "[operations.learning.SetResult]\nsuccess = true\n",
    );
    let message = mismatch(&end, "learning/SetResult.op");
    assert!(message.contains("service `learning`"), "{message}");
    assert!(message.contains("operation `SetResult`"), "{message}");
    assert!(
        message.contains("`request.success` is a string, `bool` expected"),
        "{message}"
    );
    // A missing field is a misfit too: RaceCom sends whole messages.
    let end = run(
        &set_result("{ cost = 1.5 }"),
        "[operations.learning.SetResult]\nsuccess = true\n",
    );
    assert!(mismatch(&end, "learning/SetResult.op").contains("`request.success` is missing"));
}

const GET_POSE: &str = r#"m {
  port done service("ride").operation("GetSocketPose").status == "success"
  port failed service("ride").operation("GetSocketPose").status == "error"
  entry @{ service("ride").operation("GetSocketPose").call() }@
}"#;

fn pose(n: usize) -> String {
    format!("{{ socket_pose = [{}] }}", vec!["0.5"; n].join(", "))
}

#[test]
fn a_fitting_reply_arrives() {
    let world = format!("[operations.ride.GetSocketPose]\nsuccess = {}\n", pose(16));
    assert_eq!(port(&run(GET_POSE, &world)), "done");
    let world = "[operations.ride.GetSocketPose]\nerror = \"no socket\"\n";
    assert_eq!(port(&run(GET_POSE, world)), "failed");
}

#[test]
fn a_reply_that_does_not_fit_is_an_error_naming_the_field() {
    let world = format!("[operations.ride.GetSocketPose]\nsuccess = {}\n", pose(15));
    let message = mismatch(&run(GET_POSE, &world), "ride/GetSocketPose.op");
    assert!(
        message.contains("operation `GetSocketPose` of service `ride`"),
        "{message}"
    );
    assert!(
        message.contains("`result.socket_pose` has 15 items, `[16]float` wants 16"),
        "{message}"
    );
    let world = "[operations.ride.GetSocketPose]\nerror = 42\n";
    let message = mismatch(&run(GET_POSE, world), "ride/GetSocketPose.op");
    assert!(
        message.contains("`error` is a number, `string` expected"),
        "{message}"
    );
}

const SOCKETS: &str = r#"m {
  port done service("ride").event("SocketInfo").number_of_sockets == 2
}"#;

#[test]
fn a_fitting_event_value_is_read() {
    let world = "[events.ride.SocketInfo]\nvalue = { number_of_sockets = 2 }\n";
    assert_eq!(port(&run(SOCKETS, world)), "done");
}

#[test]
fn an_event_value_that_does_not_fit_is_an_error_naming_the_field() {
    let world = "[events.ride.SocketInfo]\nvalue = { number_of_sockets = 2.5 }\n";
    let message = mismatch(&run(SOCKETS, world), "ride/SocketInfo.ev");
    assert!(
        message.contains("event `SocketInfo` of service `ride`"),
        "{message}"
    );
    assert!(
        message.contains("`SocketInfo.number_of_sockets` is 2.5, which does not fit `int`"),
        "{message}"
    );
}

#[test]
fn descriptors_are_found_by_the_names_scripts_write() {
    // `socket_info` is `SocketInfo.ev` and `getSocketPose` is `GetSocketPose.op` (lf-check's
    // one rule: case, `_` and `-` ignored), as `plug_in_vision` writes them.
    let machine = r#"m {
  port done service("ride").event("socket_info").number_of_sockets == 2
}"#;
    let world = "[events.ride.socket_info]\nvalue = { number_of_sockets = 2.5 }\n";
    let message = mismatch(&run(machine, world), "ride/SocketInfo.ev");
    assert!(message.contains("event `socket_info`"), "{message}");
    let world = "[events.ride.socket_info]\nvalue = { number_of_sockets = 2 }\n";
    assert_eq!(port(&run(machine, world)), "done");
    let machine = GET_POSE.replace("GetSocketPose", "getSocketPose");
    let world = format!("[operations.ride.getSocketPose]\nsuccess = {}\n", pose(15));
    mismatch(&run(&machine, &world), "ride/GetSocketPose.op");
    let world = format!("[operations.ride.getSocketPose]\nsuccess = {}\n", pose(16));
    assert_eq!(port(&run(&machine, &world)), "done");
}

#[test]
fn an_operation_without_a_descriptor_is_an_error() {
    let machine = r#"m {
  port done service("ride").operation("Unplug").status == "success"
  entry @{ service("ride").operation("Unplug").call({}) }@
}"#;
    let End::Error(error) = run(machine, "[operations.ride.Unplug]\nsuccess = {}\n") else {
        panic!("expected an error");
    };
    assert!(
        error.message.contains("no `Unplug.op`"),
        "{}",
        error.message
    );
}

#[test]
fn a_malformed_descriptor_is_an_error_at_its_line_and_column() {
    let error = World::load(Path::new("tests/racecom/malformed.toml")).unwrap_err();
    assert_eq!(
        error.location.file,
        Path::new("tests/racecom/malformed/Broken.op")
    );
    assert_eq!(
        (error.location.line, error.location.column),
        (2, 7),
        "{error}"
    );
    assert!(error.message.contains("`flaot`"), "{error}");
}

#[test]
fn a_missing_descriptor_folder_is_an_error_at_the_world_entry() {
    let error = World::parse(
        Path::new(WORLD),
        "[services.ride]\ndescriptors = [\"nowhere\"]\n",
    )
    .unwrap_err();
    assert_eq!(error.location.line, 2, "{error}");
    assert!(error.message.contains("nowhere"), "{error}");
}

#[test]
fn every_descriptor_of_the_corpus_reads() {
    if lf_test_support::missing_corpus() {
        return;
    }
    let platform = lf_test_support::corpus("the_reference_platform");
    let folders = [
        "2_RIDE/services/msg",
        "3_FCI/ride_integration/services/msg",
        "4_Learning/services/msg",
    ];
    let mut descriptors = lf_run::descriptor::Descriptors::default();
    for folder in folders {
        let located = |message: String| panic!("{folder}: {message}");
        lf_run::descriptor::add_folder(&mut descriptors, &platform.join(folder), &located)
            .unwrap_or_else(|e| panic!("{e}"));
    }
    assert_eq!(descriptors.operations.len(), 5);
    assert_eq!(descriptors.events.len(), 1);
    let plug_in = descriptors.operation("PlugIn").expect("PlugIn.op");
    let request = Value::from_json(&serde_json::json!({"duration": 3}));
    let misfit = lf_run::descriptor::check(&request, &plug_in.request).unwrap_err();
    assert_eq!(misfit.path, ".plug_in_params", "{misfit}");
}
