//! The built-in machines, conditions and the compiler.

use super::*;
use crate::id::KindId;

#[test]
fn builtins_are_well_formed() {
    for stop in StopRule::ALL {
        for (name, _, f) in library_with(stop) {
            assert!(f.check().is_empty(), "{name} ({stop:?}): {:?}", f.check());
        }
    }
}

#[test]
fn the_local_stop_rule_stops_for_good_after_a_delivery_with_nothing_in_sight() {
    let f = builtin_with("table-4.5", StopRule::Local).unwrap();
    let from = |s: &str| -> Vec<String> {
        f.transitions
            .iter()
            .filter(|t| t.from == s)
            .map(|t| format!("{} -> {}", t.when, t.to))
            .collect()
    };
    assert_eq!(
        from("PutIn"),
        [
            "!HoldingObject & !DetectObject -> ReturnHome",
            "!HoldingObject -> WanderForObject"
        ]
    );
    // Stopped for good: no way out of Stop, and no detour on the way.
    assert!(from("Stop").is_empty());
    assert_eq!(from("ReturnHome"), ["NearHome -> Stop", "Timer(60) -> Stop"]);
    let g = builtin("table-4.5").unwrap();
    assert!(g
        .transitions
        .iter()
        .any(|t| t.from == "Stop" && t.when.to_string() == "TaskAvailable"));
    assert_eq!(builtin_with("table-4.5", StopRule::Global), builtin("table-4.5"));
}

#[test]
fn conditions_round_trip() {
    let c = Condition::parse("HoldingObject & !DetectHome & Timer(2.5) & DetectObject(red)").unwrap();
    assert_eq!(
        c.to_string(),
        "HoldingObject & !DetectHome & Timer(2.5) & DetectObject(red)"
    );
    assert!(Condition::parse("Holding")
        .unwrap_err()
        .contains("unknown trigger `Holding`"));
    assert!(Condition::parse("NearHome(3)").is_err());
    assert!(Condition::parse("A &").is_err());
}

#[test]
fn check_finds_missing_and_unreachable_states() {
    let mut f = builtin("table-4.4").unwrap();
    f.states.push(State {
        name: "Lonely".into(),
        behaviour: Behaviour::Stop,
    });
    f.transitions.push(Transition {
        from: "PutIn".into(),
        to: "Nowhere".into(),
        when: Condition::parse("Always").unwrap(),
    });
    let errs = f.check();
    assert!(errs.contains(&FsaError::Unreachable {
        state: 9,
        name: "Lonely".into()
    }));
    assert!(errs
        .iter()
        .any(|e| matches!(e, FsaError::MissingState { name, .. } if name == "Nowhere")));
}

/// A compiled condition holds exactly when the condition read trigger
/// by trigger does: every conjunction of up to three literals (each
/// trigger, negated or not, an unknown kind and contradictions
/// included) under every combination of perception bits and lazy
/// answers.
#[test]
fn compiled_conditions_agree_with_the_triggers() {
    let kinds = ["red".to_string(), "green".to_string()];
    let triggers = [
        "Always",
        "DetectObject",
        "DetectObject(red)",
        "DetectObject(green)",
        "DetectObject(blue)",
        "NearObject",
        "HoldingObject",
        "DetectHome",
        "NearHome",
        "NoTaskLeft",
        "TaskAvailable",
        "Timer(5)",
    ];
    let literals: Vec<String> = triggers
        .iter()
        .flat_map(|t| [t.to_string(), format!("!{t}")])
        .collect();
    let mut conditions: Vec<String> = literals.clone();
    for a in &literals {
        for b in &literals {
            conditions.push(format!("{a} & {b}"));
            for c in ["NearHome", "!DetectObject(red)", "Timer(5)"] {
                conditions.push(format!("{a} & {b} & {c}"));
            }
        }
    }
    for text in &conditions {
        let cond = Condition::parse(text).unwrap();
        let compiled = CompiledCondition::new(&cond, &kinds);
        for bits in 0..32u8 {
            let facts = fact::ALWAYS | (bits << 1);
            for answers in 0..16u8 {
                let on = |i: u8| answers & (1 << i) != 0;
                let truth = |t: &Trigger| match t {
                    Trigger::Always => true,
                    Trigger::NearObject => facts & fact::NEAR_OBJECT != 0,
                    Trigger::HoldingObject => facts & fact::HOLDING_OBJECT != 0,
                    Trigger::DetectHome => facts & fact::DETECT_HOME != 0,
                    Trigger::NearHome => facts & fact::NEAR_HOME != 0,
                    Trigger::NoTaskLeft => facts & fact::NO_TASK_LEFT != 0,
                    Trigger::TaskAvailable => facts & fact::NO_TASK_LEFT == 0,
                    Trigger::DetectObject(None) => on(0),
                    Trigger::DetectObject(Some(k)) if k == "red" => on(1),
                    Trigger::DetectObject(Some(k)) if k == "green" => on(2),
                    Trigger::DetectObject(Some(_)) => false,
                    Trigger::Timer(_) => on(3),
                };
                let lazy = |t: Lazy| match t {
                    Lazy::DetectObject(None) => on(0),
                    Lazy::DetectObject(Some(KindId(0))) => on(1),
                    Lazy::DetectObject(Some(KindId(1))) => on(2),
                    Lazy::DetectObject(Some(k)) => panic!("kind {k} does not exist"),
                    Lazy::Timer(s) => {
                        assert_eq!(s, 5.0);
                        on(3)
                    }
                };
                assert_eq!(
                    compiled.holds(facts, lazy),
                    cond.holds(truth),
                    "`{text}`, facts {facts:#08b}, lazy answers {answers:#06b}"
                );
            }
        }
    }
}

#[test]
fn specialise_restricts_detect_object() {
    let f = builtin("figure-4.3").unwrap();
    assert!(f.to_dot("x").contains("DetectObject(red)"));
    assert!(!f.to_dot("x").contains("DetectObject\""));
}
