//! One view per panel of the page. Each draws from the [`crate::state::RunState`] and
//! sends what the user does over the link; the hand controller and the plots keep their
//! own small state (deflections, the plot window).

pub mod analysis;
pub mod brief;
pub mod controller;
pub mod debrief;
pub mod hand;
pub mod instructor;
pub mod logbook;
pub mod plots;
pub mod readouts;
pub mod run;
pub mod sweep;
pub mod text;
pub mod tour;
