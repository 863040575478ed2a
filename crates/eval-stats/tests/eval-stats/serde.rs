//! Estimates serialize and come back bit for bit.

use eval_stats::{Bootstrap, Curve, Profile, Scores, Statistic, Summary};

#[test]
fn summaries_profiles_and_curves_round_trip_through_json() {
    let scores = Scores::from_runs(&[[0.7, 1.3], [0.9, 1.1], [1.0, 2.5]]).expect("valid");
    let bootstrap = Bootstrap::new(3);
    let summary = bootstrap.summary(&scores);
    let json = serde_json::to_string(&summary).expect("serializes");
    assert_eq!(
        serde_json::from_str::<Summary>(&json).expect("parses"),
        summary
    );
    // 0.7 and 0.9 beat the baseline of 1 and 1.0 ties it: (2 + 1/2) / 6.
    assert!(
        json.contains("\"probability_of_improvement\":{\"point\":0.4166666666666667"),
        "{json}"
    );
    let profile = bootstrap.profile(&scores, &[0.5, 1.0, 2.0]).expect("valid");
    let json = serde_json::to_string(&profile).expect("serializes");
    assert_eq!(
        serde_json::from_str::<Profile>(&json).expect("parses"),
        profile
    );
    let curve = bootstrap
        .curve(&[scores.clone(), scores], Statistic::FractionBelow(1.2))
        .expect("valid");
    let json = serde_json::to_string(&curve).expect("serializes");
    assert!(
        json.starts_with("{\"statistic\":{\"fraction_below\":1.2}"),
        "{json}"
    );
    assert_eq!(serde_json::from_str::<Curve>(&json).expect("parses"), curve);
    let made = serde_json::to_string(&bootstrap).expect("serializes");
    assert_eq!(made, r#"{"resamples":2000,"confidence":0.95,"seed":3}"#);
}
