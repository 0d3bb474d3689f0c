//! Plane and solid geometry the case description, the seeding and the comparisons share, free
//! of rapier and parry: [`polygon`], the simple polygons of 2D sections.

pub mod polygon;
