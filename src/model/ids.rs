//! Reserved ids of the four walls in `/contacts.j`.
//!
//! A wall is always the `j` side of a contact. Ids are the top four values of `u32`, so they
//! never collide with grain ids (dense, starting at 0).

/// Bottom wall (fixed floor, y = bottom).
pub const WALL_BOTTOM: u32 = u32::MAX - 3;
/// Right wall (x = right).
pub const WALL_RIGHT: u32 = u32::MAX - 2;
/// Top wall (y = top), driven at v_y during shear.
pub const WALL_TOP: u32 = u32::MAX - 1;
/// Left wall (x = left).
pub const WALL_LEFT: u32 = u32::MAX;

/// True if `id` is one of the reserved wall ids.
#[inline]
pub fn is_wall(id: u32) -> bool {
    id >= WALL_BOTTOM
}

/// The four walls of the biaxial box.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Wall {
    Bottom,
    Right,
    Top,
    Left,
}

impl Wall {
    /// All walls, in id order.
    pub const ALL: [Wall; 4] = [Wall::Bottom, Wall::Right, Wall::Top, Wall::Left];

    /// The reserved contact id of this wall.
    pub fn id(self) -> u32 {
        match self {
            Wall::Bottom => WALL_BOTTOM,
            Wall::Right => WALL_RIGHT,
            Wall::Top => WALL_TOP,
            Wall::Left => WALL_LEFT,
        }
    }

    /// The wall with this reserved id, if it is one.
    pub fn from_id(id: u32) -> Option<Wall> {
        match id {
            WALL_BOTTOM => Some(Wall::Bottom),
            WALL_RIGHT => Some(Wall::Right),
            WALL_TOP => Some(Wall::Top),
            WALL_LEFT => Some(Wall::Left),
            _ => None,
        }
    }

    /// Outward unit normal of the wall's half-space boundary, pointing from the grains into the
    /// wall (the contact normal n from grain i to wall j).
    pub fn normal(self) -> [f64; 2] {
        match self {
            Wall::Bottom => [0.0, -1.0],
            Wall::Right => [1.0, 0.0],
            Wall::Top => [0.0, 1.0],
            Wall::Left => [-1.0, 0.0],
        }
    }

    /// Lower-case name, as used in `/walls` field names.
    pub fn name(self) -> &'static str {
        match self {
            Wall::Bottom => "bottom",
            Wall::Right => "right",
            Wall::Top => "top",
            Wall::Left => "left",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wall_ids_round_trip_and_are_walls() {
        for w in Wall::ALL {
            assert_eq!(Wall::from_id(w.id()), Some(w));
            assert!(is_wall(w.id()));
        }
        assert!(!is_wall(0));
        assert!(!is_wall(WALL_BOTTOM - 1));
        assert_eq!(Wall::from_id(12), None);
    }
}
