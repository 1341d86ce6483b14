//! [`FrameAssembler`]: decoded chunks, fed in file order, back into [`Frame`]s.
//!
//! A frame is its `/particles`, `/contacts` and frame-rate `/walls` messages (same frame index,
//! in that order); a frame missing a member (lost to damage) is counted and skipped. The
//! assembler is the sequential end of [`FrameChunks`](super::FrameChunks): the chunks may be
//! decoded anywhere, in any order, and the frames, errors and damage reports come out exactly as
//! a single reader walking the file would produce them (damage reports get their "last good
//! time" here, from the messages fed before them).

use std::collections::VecDeque;
use std::path::PathBuf;

use super::chunks::DecodedChunk;
use super::damage::Damage;
use super::reader::Record;
use crate::error::{Error, Result};
use crate::model::Frame;
use crate::schema::{Contacts, Particles};

/// Builds frames from decoded chunks fed in file order.
pub struct FrameAssembler {
    path: PathBuf,
    queue: VecDeque<Record>,
    /// The decode error that ends the stream, once the records before it are used up.
    error: Option<Error>,
    /// A decode error was fed: later chunks are ignored.
    failed: bool,
    pending: Option<(Option<Particles>, Option<Contacts>)>,
    dropped: u64,
    contacts_seen: u64,
    reported_missing: bool,
    damages: Vec<Damage>,
    last_time: u64,
}

impl FrameAssembler {
    /// An assembler for the file at `path` (named in errors).
    pub fn new(path: PathBuf) -> FrameAssembler {
        FrameAssembler {
            path,
            queue: VecDeque::new(),
            error: None,
            failed: false,
            pending: None,
            dropped: 0,
            contacts_seen: 0,
            reported_missing: false,
            damages: Vec::new(),
            last_time: 0,
        }
    }

    /// Feed the next chunk in file order.
    pub fn feed(&mut self, c: DecodedChunk) {
        if self.failed {
            return;
        }
        if let Some(mut d) = c.damage {
            d.last_good_time_ns = self.last_time;
            self.damages.push(d);
        }
        self.last_time = self.last_time.max(c.last_time);
        self.queue.extend(c.records);
        if let Some(e) = c.error {
            self.error = Some(e);
            self.failed = true;
        }
    }

    /// False once a decode error was fed (the stream ends after it; see [`FrameAssembler::end`]).
    pub fn wants_more(&self) -> bool {
        !self.failed
    }

    /// The next complete frame from what was fed, or the decode error that ends the stream;
    /// `None` when more chunks are needed.
    pub fn next_frame(&mut self) -> Option<Result<Frame>> {
        while let Some(rec) = self.queue.pop_front() {
            match rec {
                Record::Particles(p) => {
                    if self.pending.replace((Some(p), None)).is_some() {
                        self.dropped += 1;
                    }
                }
                Record::Contacts(c) => {
                    self.contacts_seen += 1;
                    match self.pending.as_mut() {
                        Some((Some(p), slot @ None)) if p.frame == c.frame => *slot = Some(c),
                        _ => {
                            self.pending = None;
                            self.dropped += 1;
                        }
                    }
                }
                Record::Walls(w) if w.frame >= 0 => match self.pending.take() {
                    Some((Some(p), Some(c))) if p.frame == w.frame as u64 && c.frame == p.frame => {
                        return Some(Ok(Frame { particles: p, contacts: c, walls: w }));
                    }
                    Some(_) => self.dropped += 1,
                    None => self.dropped += 1,
                },
                _ => {}
            }
        }
        self.error.take().map(Err)
    }

    /// End of the stream (no more chunks, or after a decode error): counts a frame left
    /// incomplete, and once reports a file without any `/contacts` message
    /// (`contacts_registered`: whether the channel exists, for the hint).
    pub fn end(&mut self, contacts_registered: bool) -> Option<Result<Frame>> {
        if self.pending.take().is_some() {
            self.dropped += 1;
        }
        if self.contacts_seen == 0 && !self.reported_missing {
            self.reported_missing = true;
            let mut hint = if contacts_registered {
                "the channel is registered but holds no messages".to_string()
            } else {
                "no such channel in the file".to_string()
            };
            hint.push_str("; cells need /contacts and /particles");
            if let Some(d) = self.damages.first() {
                hint.push_str(&format!(" ({d})"));
            }
            return Some(Err(Error::MissingChannel { path: self.path.clone(), channel: "/contacts".into(), hint }));
        }
        None
    }

    /// Damage met so far (truncation, corrupt chunks), in file order.
    pub fn damage(&self) -> &[Damage] {
        &self.damages
    }

    /// Frames seen only in part (a member message lost to damage) and so not yielded.
    pub fn incomplete_frames(&self) -> u64 {
        self.dropped
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::schema::Walls;

    fn chunk(records: Vec<Record>) -> DecodedChunk {
        DecodedChunk { records, ..Default::default() }
    }

    #[test]
    fn frames_span_chunks_and_incomplete_ones_are_counted() {
        let p = |f| Record::Particles(Particles { frame: f, ..Default::default() });
        let c = |f| Record::Contacts(Contacts { frame: f, ..Default::default() });
        let w = |f| Record::Walls(Walls { frame: f, ..Default::default() });
        let mut a = FrameAssembler::new("x.mcap".into());
        a.feed(chunk(vec![w(-1), p(0)]));
        assert!(a.next_frame().is_none(), "frame 0 needs its contacts and walls");
        a.feed(chunk(vec![c(0), w(0), p(1)]));
        assert_eq!(a.next_frame().unwrap().unwrap().particles.frame, 0);
        assert!(a.next_frame().is_none());
        a.feed(chunk(vec![p(2)])); // frame 1 lost its contacts
        a.feed(chunk(vec![c(2), w(2)]));
        assert_eq!(a.next_frame().unwrap().unwrap().particles.frame, 2);
        assert_eq!(a.incomplete_frames(), 1);
        assert!(a.end(true).is_none());
    }

    #[test]
    fn damage_gets_the_last_good_time_and_a_missing_channel_is_reported() {
        let mut a = FrameAssembler::new("x.mcap".into());
        a.feed(DecodedChunk { last_time: 7, ..Default::default() });
        let d = Damage {
            kind: super::super::DamageKind::CorruptChunk,
            offset: 1,
            file_len: 2,
            last_good_time_ns: 0,
            lost_time_ns: None,
            resumed: true,
            detail: String::new(),
        };
        a.feed(DecodedChunk { damage: Some(d), ..Default::default() });
        assert_eq!(a.damage()[0].last_good_time_ns, 7);
        assert!(matches!(a.end(false), Some(Err(Error::MissingChannel { .. }))));
        assert!(a.end(false).is_none(), "reported once");
    }
}
