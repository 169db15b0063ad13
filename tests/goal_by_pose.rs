//! A goal given by the moving part's assembled pose is the state classified there: on
//! `peg_in_hole` the peg seated on the hole's floor is exactly the goal its labels name.

mod common;

use comply::Task;

/// `tasks/peg_in_hole.toml` with its `[goal]` table replaced by `goal`.
fn with_goal(goal: &str) -> Result<Task, comply::Error> {
    let text = std::fs::read_to_string(common::tasks_dir().join("peg_in_hole.toml")).unwrap();
    let at = text.find("[goal]").unwrap();
    let end = text.find("[sampling]").unwrap();
    let text = format!("{}{goal}\n\n{}", &text[..at], &text[end..]);
    Task::from_toml(&text, common::tasks_dir())
}

#[test]
fn the_peg_seated_on_the_floor_is_the_goal_its_labels_name() {
    let by_labels = common::shipped("peg_in_hole").goal.unwrap();
    // The floor's top is at z = −0.020 and the peg is 60 mm tall: seated, its centre is at 0.010.
    let by_pose = with_goal("[goal]\npose = { position = [0.0, 0.0, 0.010] }")
        .unwrap()
        .goal
        .unwrap();
    assert_eq!(by_pose.state, by_labels.state);
    let mut a = by_pose.labels.clone();
    let mut b = by_labels.labels.clone();
    a.sort();
    b.sort();
    assert_eq!(a, b);
}

#[test]
fn a_goal_pose_touching_nothing_both_or_neither_are_bad_input() {
    for (goal, key, why) in [
        (
            "[goal]\npose = { position = [0.0, 0.0, 0.05] }",
            "`goal.pose`",
            "touches nothing",
        ),
        (
            "[goal]\ncontacts = [\"hole.floor:+z / peg:-x-y-z\"]\npose = { position = [0.0, 0.0, 0.010] }",
            "`goal.contacts`",
            "not both",
        ),
        (
            "[goal]\ntrack = [1.0, 0.0, 0.0]",
            "`goal`",
            "needs `contacts`",
        ),
    ] {
        let e = with_goal(goal).unwrap_err();
        assert!(e.is_bad_input());
        let message = e.to_string();
        assert!(
            message.contains(key) && message.contains(why),
            "{goal}: {message}"
        );
    }
}
