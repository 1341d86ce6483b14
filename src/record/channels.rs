//! The channels of a quadron recording: topic, schema name and what each carries.
//!
//! See `schemas/README.md` for the full description with units.

use crate::schema::names;

/// One channel of the record format.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Topic {
    /// `/run`: once, the run's config, seed, code version and parsed parameters.
    Run,
    /// `/particles`: per analysis frame, packed per-grain columns.
    Particles,
    /// `/contacts`: per analysis frame, packed per-contact columns.
    Contacts,
    /// `/walls`: per analysis frame and at the stats rate.
    Walls,
    /// `/stats`: scalar run statistics at the stats rate.
    Stats,
    /// `/scene`: `foxglove.SceneUpdate` at the display rate (kept in chunks of its own).
    Scene,
}

impl Topic {
    /// Every topic, in the order channels are registered in a file.
    pub const ALL: [Topic; 6] = [
        Topic::Run,
        Topic::Particles,
        Topic::Contacts,
        Topic::Walls,
        Topic::Stats,
        Topic::Scene,
    ];

    /// The channels an analysis needs (everything but the display scene).
    pub const ANALYSIS: [Topic; 5] = [
        Topic::Run,
        Topic::Particles,
        Topic::Contacts,
        Topic::Walls,
        Topic::Stats,
    ];

    /// MCAP topic name.
    pub fn name(self) -> &'static str {
        match self {
            Topic::Run => "/run",
            Topic::Particles => "/particles",
            Topic::Contacts => "/contacts",
            Topic::Walls => "/walls",
            Topic::Stats => "/stats",
            Topic::Scene => "/scene",
        }
    }

    /// Fully qualified protobuf message name (MCAP schema name).
    pub fn schema_name(self) -> &'static str {
        match self {
            Topic::Run => names::RUN,
            Topic::Particles => names::PARTICLES,
            Topic::Contacts => names::CONTACTS,
            Topic::Walls => names::WALLS,
            Topic::Stats => names::STATS,
            Topic::Scene => names::SCENE,
        }
    }

    /// The topic with this MCAP name, if it is one of ours.
    pub fn from_name(name: &str) -> Option<Topic> {
        Topic::ALL.into_iter().find(|t| t.name() == name)
    }
}

/// A set of topics, as a bit mask (cheap to copy and test on the hot path).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct TopicSet(u8);

impl TopicSet {
    /// No topic.
    pub const EMPTY: TopicSet = TopicSet(0);

    /// A set holding `topics`.
    pub fn of(topics: &[Topic]) -> TopicSet {
        topics.iter().fold(TopicSet::EMPTY, |s, &t| s.with(t))
    }

    /// Every topic.
    pub fn all() -> TopicSet {
        TopicSet::of(&Topic::ALL)
    }

    /// This set plus `t`.
    pub fn with(self, t: Topic) -> TopicSet {
        TopicSet(self.0 | 1 << t as u8)
    }

    /// True if `t` is in the set.
    pub fn contains(self, t: Topic) -> bool {
        self.0 & (1 << t as u8) != 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        for t in Topic::ALL {
            assert_eq!(Topic::from_name(t.name()), Some(t));
        }
        assert_eq!(Topic::from_name("/nope"), None);
    }

    #[test]
    fn topic_sets() {
        let s = TopicSet::of(&[Topic::Contacts, Topic::Run]);
        assert!(s.contains(Topic::Contacts) && s.contains(Topic::Run));
        assert!(!s.contains(Topic::Scene));
        assert!(TopicSet::all().contains(Topic::Scene));
    }
}
