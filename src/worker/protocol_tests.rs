//! The protocol's messages read back as sent; malformed ones are errors.

use super::*;

fn every_to_worker() -> Vec<ToWorker> {
    vec![
        ToWorker::Open {
            name: "a.zip".into(),
            weights: [2.0, 1.0, 4.0, 14.0],
            cost: None,
            first: None,
        },
        ToWorker::Files {
            name: "2 files".into(),
            names: vec!["1.obj".into(), "2.obj".into()],
            weights: [1.0, 0.0, 0.0, 0.0],
            cost: Some("localized".into()),
            first: Some(crate::worker::steps::FirstStep {
                display: crate::app::command::Display::default(),
                simplify: true,
                from_instances: 200_000,
            }),
        },
        ToWorker::Summarize {
            weights: [2.0, 1.0, 4.0, 14.0],
            cost: Some("paper".into()),
        },
        ToWorker::Adopt {
            pieces: 3,
            summary: Some(("{}".into(), 4)),
        },
        ToWorker::Adopt {
            pieces: 1,
            summary: None,
        },
        ToWorker::Bundle {
            name: "demo.zip".into(),
            summary: "{}".into(),
            view: "level=3&step=1".into(),
        },
        ToWorker::GifStart {
            width: 480,
            height: 264,
        },
        ToWorker::GifFrame {
            width: 934,
            height: 513,
            delay_cs: 60,
        },
        ToWorker::GifEnd {
            name: "demo-level4.gif".into(),
        },
        ToWorker::GifCancel,
        ToWorker::Marks {
            token: 7,
            node: 12,
            shape: [25, 9000, 4100],
        },
        ToWorker::Quality {
            token: 7,
            k: 2,
            steps: vec![vec![1, 2], vec![3]],
            shape: [4, 9000, 4100],
        },
        ToWorker::Draw {
            ask: crate::worker::steps::DrawAsk {
                summary: 2,
                node: 12,
                level: 5,
                display: crate::app::command::Display {
                    wireframe: true,
                    ..Default::default()
                },
            },
        },
    ]
}

fn every_to_page() -> Vec<ToPage> {
    vec![
        ToPage::Ready,
        ToPage::Progress {
            phase: WorkPhase::Graph,
            done: 3,
            total: 9,
            memory: 1 << 30,
        },
        ToPage::Session {
            info: SessionInfo {
                snapshots: 25,
                skipped: vec!["notes.txt".into()],
                seconds: 0.25,
                readers: 2,
                warm_readers: 2,
                bundle_view: None,
                pieces: 1,
                facts: crate::worker::steps::SessionFacts {
                    deltas: 2,
                    instances: 9,
                    vertices: 7,
                    name: "0001.obj".into(),
                    labels: vec!["".into(), "Draw".into()],
                    areas: vec![0.0, 1.0 / 3.0],
                    artist_views: 1,
                    min: [-1.0, 0.5, 0.0],
                    extent: 2.0,
                },
            },
        },
        ToPage::Session {
            info: SessionInfo {
                snapshots: 25,
                skipped: vec![],
                seconds: 0.0,
                readers: 0,
                warm_readers: 0,
                bundle_view: Some("level=5".into()),
                pieces: 19,
                facts: Default::default(),
            },
        },
        ToPage::Pieces { pieces: 3 },
        ToPage::Bundle {
            name: "demo.3dflow".into(),
        },
        ToPage::Spares { helpers: 2 },
        ToPage::GifProgress { frames: 3 },
        ToPage::Gif {
            name: "demo-level4.gif".into(),
            frames: 4,
            width: 480,
            height: 264,
        },
        ToPage::Summary {
            json: "{\"merges\":[]}".into(),
            number: 1,
            seconds: 0.5,
            memory: 0,
            first: None,
        },
        ToPage::Marks {
            token: 7,
            node: 12,
            error: None,
            seconds: 0.25,
        },
        ToPage::Marks {
            token: 7,
            node: 12,
            error: Some("the worker holds another session".into()),
            seconds: 0.0,
        },
        ToPage::Quality {
            token: 7,
            k: 2,
            quality: Some(super::super::quality::QualityMsg {
                k: 2,
                summary: super::super::quality::MeasureMsg {
                    dispersion: 0.1,
                    spread: 0.25,
                    area: 1.0 / 3.0,
                    steps: 2,
                },
                uniform: super::super::quality::MeasureMsg {
                    dispersion: 0.2,
                    spread: 0.5,
                    area: 0.0,
                    steps: 2,
                },
            }),
            error: None,
            seconds: 0.1,
        },
        ToPage::Quality {
            token: 7,
            k: 2,
            quality: None,
            error: Some("the worker holds another session".into()),
            seconds: 0.0,
        },
        ToPage::Drawn {
            info: crate::worker::steps::DrawnInfo {
                summary: 2,
                node: 12,
                faces: 100,
                max_magnitude: 0.25,
                added: 4,
                deleted: 2,
                from_initial: false,
                artist: Some(([0.0, 1.0, 2.0], [0.0, 0.0, -1.0])),
                error: None,
                seconds: 0.01,
            },
        },
        ToPage::Summary {
            json: "{\"merges\":[]}".into(),
            number: 3,
            seconds: 0.25,
            memory: 1 << 20,
            first: Some(Box::new(crate::worker::steps::FirstDrawn {
                ask: crate::worker::steps::DrawAsk {
                    summary: 3,
                    node: 40,
                    level: 8,
                    display: crate::app::command::Display::default(),
                },
                info: crate::worker::steps::DrawnInfo {
                    summary: 3,
                    node: 40,
                    faces: 10,
                    seconds: 0.2,
                    ..Default::default()
                },
            })),
        },
        ToPage::Error {
            message: "a.zip › 1.obj, line 7: bad index".into(),
        },
    ]
}

#[test]
fn every_message_reads_back_as_sent() {
    for m in every_to_worker() {
        let back: ToWorker = decode(&encode(&m), m.buffers(), "the page").expect("reads");
        assert_eq!(back, m);
    }
    for m in every_to_page() {
        let back: ToPage = decode(&encode(&m), m.buffers(), "the worker").expect("reads");
        assert_eq!(back, m);
    }
    assert_eq!(
        encode(&ToPage::Progress {
            phase: WorkPhase::Reading,
            done: 1,
            total: 2,
            memory: 65536,
        }),
        r#"{"kind":"progress","phase":"reading","done":1,"total":2,"memory":65536}"#
    );
}

#[test]
fn a_malformed_message_is_an_error_never_a_default() {
    for (json, want) in [
        (r#"{"kind":"progress","phase":"reading","done":1}"#, "total"),
        (
            r#"{"kind":"progress","phase":"dreaming","done":1,"total":2}"#,
            "dreaming",
        ),
        (
            r#"{"kind":"progress","phase":"graph","done":"1","total":2}"#,
            "invalid type",
        ),
        (r#"{"kind":"summary","json":"{}","number":1}"#, "seconds"),
        (r#"{"kind":"hello"}"#, "hello"),
        (
            r#"{"kind":"summary","json":"{}","number":1,"seconds":1,"extra":1}"#,
            "extra",
        ),
        ("not json", "malformed"),
    ] {
        let e = decode::<ToPage>(json, 0, "the worker").expect_err(json);
        assert!(e.contains(want) && e.contains("the worker"), "{json}: {e}");
    }
    let e = decode::<ToPage>(
        r#"{"kind":"session","info":{"snapshots":1,"skipped":[],"seconds":0}}"#,
        0,
        "the worker",
    )
    .expect_err("no count of pieces");
    assert!(e.contains("pieces"), "{e}");
    let e = decode::<ToPage>(
        r#"{"kind":"session","info":{"snapshots":1,"skipped":[],"seconds":0,"pieces":2,"facts":{"deltas":0,"instances":0,"vertices":0,"name":"","labels":[],"areas":[],"artist_views":0,"min":[0,0,0],"extent":1}}}"#,
        1,
        "the worker",
    )
    .expect_err("a piece missing");
    assert!(e.contains("1 buffers instead of 2"), "{e}");
    // A summary with its first step travels with the step's five buffers.
    let with_first = every_to_page()
        .into_iter()
        .find(|m| matches!(m, ToPage::Summary { first: Some(_), .. }))
        .expect("a summary with its first step");
    assert_eq!(with_first.buffers(), crate::worker::steps::BUFFERS);
    let e = decode::<ToPage>(&encode(&with_first), 0, "the worker")
        .expect_err("a first step without its buffers");
    assert!(e.contains("0 buffers instead of 5"), "{e}");
    let e = decode::<ToPage>(
        r#"{"kind":"session","info":{"snapshots":1,"skipped":[],"seconds":0,"pieces":1}}"#,
        1,
        "the worker",
    )
    .expect_err("no facts");
    assert!(e.contains("facts"), "{e}");
    let e = decode::<ToPage>(
        r#"{"kind":"drawn","info":{"summary":1,"node":0,"faces":0,"max_magnitude":0,"added":0,"deleted":0,"from_initial":false,"seconds":0}}"#,
        1,
        "the worker",
    )
    .expect_err("a drawn step without its buffers");
    assert!(e.contains("1 buffers instead of 5"), "{e}");
    let e = decode::<ToWorker>(
        r#"{"kind":"files","name":"x","names":["a.obj"],"weights":[1,1,1,1]}"#,
        2,
        "the page",
    )
    .expect_err("two buffers for one name");
    assert!(e.contains("2 buffers instead of 1"), "{e}");
}

#[test]
fn weights_are_checked_where_they_arrive() {
    let ok = ToWorker::Summarize {
        weights: [2.0, 1.0, 4.0, 14.0],
        cost: None,
    };
    assert_eq!(ok.weights(), Some(Ok(Weights([2.0, 1.0, 4.0, 14.0]))));
    assert_eq!(
        ok.cost(),
        Ok(crate::flow::CostKind::Paper),
        "paper when none is named"
    );
    let bad = ToWorker::Summarize {
        weights: [-1.0, 1.0, 4.0, 14.0],
        cost: Some("cheap".into()),
    };
    assert!(matches!(bad.weights(), Some(Err(e)) if e.contains("refused")));
    assert!(matches!(bad.cost(), Err(e) if e.contains("'cheap'")));
    let loc = ToWorker::Summarize {
        weights: [2.0, 1.0, 4.0, 14.0],
        cost: Some("localized".into()),
    };
    assert_eq!(loc.cost(), Ok(crate::flow::CostKind::Localized));
    assert_eq!(
        ToWorker::Adopt {
            pieces: 1,
            summary: None
        }
        .weights(),
        None
    );
}

#[test]
fn phases_map_both_ways() {
    for p in [Phase::Reading, Phase::Graph, Phase::Summarizing] {
        assert_eq!(Phase::from(WorkPhase::from(p)), p);
    }
}
