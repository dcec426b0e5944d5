//! A fit's curves as CSV and OpenSim `.mot`: the columns named with their side and unit, 101
//! rows, and every number equal to the stored fit's curves.

use serde_json::{Value, json};

use crate::fits::{BOTH_LEGS, fit, recording_of, winter_recording};
use crate::support::{TestApp, spawn_app};

/// The stored curves of a fit, as the export's columns should carry them.
fn expected_columns(result: &Value) -> Vec<(String, Vec<f64>)> {
    let numbers = |v: &Value| -> Vec<f64> {
        v.as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect()
    };
    let mut columns = vec![(
        "percent_gait_cycle".to_string(),
        (0..=100).map(f64::from).collect(),
    )];
    for leg in result["fit"]["legs"].as_array().unwrap() {
        let side = leg["side"].as_str().unwrap();
        for joint in ["hip", "knee"] {
            let key = format!("{joint}_flexion_deg");
            columns.push((
                format!("{joint}_flexion_{side}_recorded_deg"),
                numbers(&leg["target_cycle"][&key]),
            ));
            columns.push((
                format!("{joint}_flexion_{side}_device_deg"),
                numbers(&leg["predicted_cycle"][&key]),
            ));
        }
    }
    columns
}

/// Header and rows of a delimited table.
fn parse(text: &str, separator: char) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut lines = text.lines();
    let header = lines
        .next()
        .unwrap()
        .split(separator)
        .map(str::to_string)
        .collect();
    let rows = lines
        .map(|line| {
            line.split(separator)
                .map(|cell| {
                    cell.parse::<f64>()
                        .unwrap_or_else(|e| panic!("{cell:?}: {e}"))
                })
                .collect()
        })
        .collect();
    (header, rows)
}

fn column(header: &[String], rows: &[Vec<f64>], name: &str) -> Vec<f64> {
    let k = header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name} in {header:?}"));
    rows.iter().map(|r| r[k]).collect()
}

async fn check_exports(app: &TestApp, at: &str, result: &Value) {
    let expected = expected_columns(result);

    let response = app.get(&format!("{at}/curves.csv")).await;
    assert_eq!(response.status(), 200);
    assert_eq!(
        response.headers()["content-type"],
        "text/csv; charset=utf-8"
    );
    let disposition = response.headers()["content-disposition"].to_str().unwrap();
    assert!(
        disposition.starts_with("attachment; filename=\"fit-")
            && disposition.ends_with("-curves.csv\""),
        "{disposition}"
    );
    let (header, rows) = parse(&response.text().await.unwrap(), ',');
    let names: Vec<&str> = expected.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(header, names);
    assert_eq!(rows.len(), 101);
    for (name, values) in &expected {
        assert_eq!(&column(&header, &rows, name), values, "{name}");
    }

    let response = app.get(&format!("{at}/curves.mot")).await;
    assert_eq!(response.status(), 200);
    assert!(
        response.headers()["content-disposition"]
            .to_str()
            .unwrap()
            .ends_with("-curves.mot\"")
    );
    let text = response.text().await.unwrap();
    let (head, table) = text.split_once("endheader\n").expect("an OpenSim header");
    let head: Vec<&str> = head.lines().collect();
    assert!(!head[0].contains('='), "the name line: {:?}", head[0]);
    assert!(head.contains(&"version=1"), "{head:?}");
    assert!(head.contains(&"nRows=101"), "{head:?}");
    assert!(head.contains(&"inDegrees=yes"), "{head:?}");
    let columns = format!("nColumns={}", expected.len() + 1);
    assert!(head.contains(&columns.as_str()), "{head:?}");
    let (header, rows) = parse(table, '\t');
    assert_eq!(header[0], "time");
    assert_eq!(&header[1..], names);
    assert_eq!(rows.len(), 101);
    for (name, values) in &expected {
        assert_eq!(&column(&header, &rows, name), values, "{name}");
    }
    // The time within the cycle: percent of the fit's cycle time.
    let cycle_s = result["fit"]["cycle_time_s"].as_f64().unwrap();
    let time = column(&header, &rows, "time");
    for (j, t) in time.iter().enumerate() {
        assert!(
            (t - j as f64 / 100.0 * cycle_s).abs() < 1e-12,
            "row {j}: {t}"
        );
    }
    assert_eq!(time[100], cycle_s);
}

#[tokio::test]
async fn one_leg_curves_are_the_stored_fit_s_in_csv_and_mot() {
    let app = spawn_app().await;
    let recording = winter_recording(&app, "W1").await;
    let (at, created) = fit(&app, &recording, json!({"side": "right"})).await;
    assert_eq!(expected_columns(&created["result"]).len(), 5);
    check_exports(&app, &at, &created["result"]).await;
}

#[tokio::test]
async fn both_legs_curves_have_four_columns_per_leg() {
    let app = spawn_app().await;
    let recording = recording_of(
        &app,
        json!({"identifier": "B1", "height_m": 1.75}),
        json!({}),
        BOTH_LEGS,
    )
    .await;
    let (at, created) = fit(&app, &recording, json!({"side": "both"})).await;
    let columns = expected_columns(&created["result"]);
    assert_eq!(columns.len(), 9);
    assert_eq!(columns[1].0, "hip_flexion_left_recorded_deg");
    assert_eq!(columns[8].0, "knee_flexion_right_device_deg");
    check_exports(&app, &at, &created["result"]).await;
}
