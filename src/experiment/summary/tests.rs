use super::*;

#[test]
fn commands_are_written_with_integer_values_as_integers() {
    let j = |u: [f64; 2]| serde_json::to_string(&Cmd::from(u)).unwrap();
    assert_eq!(j([0.0, -1.0]), "[0,-1]");
    assert_eq!(j([0.5, -0.0]), "[0.5,0]");
    assert_eq!(j([2.25, f64::NAN]), "[2.25,null]");
    let back: Cmd = serde_json::from_str("[0,-1.5]").unwrap();
    assert_eq!(back, [0.0, -1.5]);
    assert_eq!(back.to_string(), "(0, -1.5)");
}

#[test]
fn method_tables_keep_their_order_and_images_widen() {
    #[derive(Serialize, Deserialize, PartialEq, Debug)]
    struct M {
        #[serde(with = "in_order")]
        m: Vec<(String, u8)>,
        #[serde(with = "wide")]
        g: Vec<f32>,
    }
    let m = M {
        m: vec![("b".into(), 1), ("a".into(), 2)],
        g: vec![0.05, f32::INFINITY],
    };
    let text = serde_json::to_string(&m).unwrap();
    assert_eq!(
        text,
        r#"{"m":{"b":1,"a":2},"g":[0.05000000074505806,null]}"#
    );
    assert_eq!(serde_json::from_str::<M>(&text).unwrap(), m);
}
