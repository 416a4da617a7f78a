//! Cycles of cells (section 3) and the tiling of a chordless cycle by the case analysis of
//! Lemma 12.
//!
//! A cell of a cycle is *straight* if its two cycle legs are opposite, a *corner* otherwise. Once
//! everything off the cycle is tiled, a cell of a chordless cycle has only its two cycle legs free
//! (the incoming leg towards its predecessor, the outgoing one towards its successor), and acts as
//! a gate between them:
//! - a straight cell whose other legs differ passes its colour on (`in = out`);
//! - a straight cell `S` whose other legs agree flips it (`in ≠ out`);
//! - a corner `L(a, b)`, with `a` on the leg opposite `in` and `b` opposite `out`:
//!   `in = a ⇒ out ≠ b` and `in ≠ a ⇒ out = b`.

use std::collections::HashMap;

use rand::Rng;

use super::condition::{Condition, pick};
use super::grid::{Grid, NONE, opposite};
use super::tiles::BrickTiles;
use super::tileset::Permissive;

/// For each cell of `cycle`, the sides of its incoming and outgoing legs.
pub(crate) fn cycle_sides(grid: &Grid, cycle: &[usize]) -> Vec<(usize, usize)> {
    let l = cycle.len();
    (0..l)
        .map(|k| {
            let towards =
                |j: usize| grid.side_towards(cycle[k], cycle[j]).expect("consecutive cycle cells are adjacent");
            (towards((k + l - 1) % l), towards((k + 1) % l))
        })
        .collect()
}

pub(crate) fn has_corner(sides: &[(usize, usize)]) -> bool {
    sides.iter().any(|&(i, o)| o != opposite(i))
}

/// Shortens `cycle`, which has a corner, along its chords until it has none, keeping a corner.
///
/// A chord splits a cycle in two; both halves cannot be straight, since a straight cycle is a
/// whole row or column of a torus and two of them never share an edge. On a plain board every
/// cycle has corners; this is only needed for the later cycles of a torus, see `solve`.
pub(crate) fn chordless_with_corner(grid: &Grid, mut cycle: Vec<usize>) -> Vec<usize> {
    loop {
        let l = cycle.len();
        let pos: HashMap<usize, usize> = cycle.iter().enumerate().map(|(k, &c)| (c, k)).collect();
        let chord = (0..l).find_map(|k| {
            (0..4).find_map(|side| {
                let j = *pos.get(&grid.step(cycle[k], side))?;
                let consecutive = j == (k + 1) % l || k == (j + 1) % l;
                (!consecutive).then_some((k.min(j), k.max(j)))
            })
        });
        let Some((k, j)) = chord else { return cycle };
        let inner = cycle[k..=j].to_vec();
        cycle = if has_corner(&cycle_sides(grid, &inner)) {
            inner
        } else {
            cycle[j..].iter().chain(&cycle[..=k]).copied().collect()
        };
    }
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Gate {
    Pass,
    Flip,
    Corner { a: u8, b: u8 },
}

struct CycleTiling<'a, R> {
    grid: &'a mut Grid,
    cycle: &'a [usize],
    sides: Vec<(usize, usize)>,
    tiles: &'a Permissive<BrickTiles>,
    colors: usize,
    rng: &'a mut R,
}

impl<R: Rng> CycleTiling<'_, R> {
    fn gate(&self, k: usize) -> Gate {
        let (i, o) = self.sides[k];
        let legs = self.grid.legs(self.cycle[k]);
        if o == opposite(i) {
            if legs[(i + 1) & 3] == legs[(i + 3) & 3] { Gate::Flip } else { Gate::Pass }
        } else {
            Gate::Corner { a: legs[opposite(i)], b: legs[opposite(o)] }
        }
    }

    fn in_color(&self, k: usize) -> u8 {
        self.grid.edge[self.grid.edge_index(self.cycle[k], self.sides[k].0)]
    }

    fn set_out(&mut self, k: usize, color: u8) {
        let e = self.grid.edge_index(self.cycle[k], self.sides[k].1);
        self.grid.edge[e] = color;
    }

    /// A random colour other than those in `avoid` (at most two: #C ≥ 3).
    fn color_avoiding(&mut self, avoid: &[u8]) -> u8 {
        pick(Condition::Any, avoid, self.colors, self.rng).expect("#C >= 3")
    }

    /// Tiles cells `from, from + 1, …` up to but not including `to`, each with its incoming leg
    /// set and its outgoing one free, by Def. 7.
    fn run(&mut self, from: usize, to: usize) {
        let l = self.cycle.len();
        let mut k = from % l;
        while k != to % l {
            let legs = self.grid.legs(self.cycle[k]);
            let out = self.tiles.complete(legs, self.sides[k].1, self.rng);
            self.set_out(k, out);
            k = (k + 1) % l;
        }
    }
}

/// Lemma 12: tiles a chordless cycle with at least one corner, all of whose legs off the cycle
/// are set except unconstrained ones (given a random colour here).
pub(crate) fn tile_cycle<R: Rng>(
    grid: &mut Grid,
    cycle: &[usize],
    tiles: &Permissive<BrickTiles>,
    colors: usize,
    rng: &mut R,
) {
    let sides = cycle_sides(grid, cycle);
    for (&cell, &(i, o)) in cycle.iter().zip(&sides) {
        for side in (0..4).filter(|&s| s != i && s != o) {
            let e = grid.edge_index(cell, side);
            if grid.edge[e] == NONE {
                grid.edge[e] = pick(Condition::Any, &[], colors, rng).expect("#C >= 3");
            }
        }
    }
    let mut t = CycleTiling { grid, cycle, sides, tiles, colors, rng };
    let l = cycle.len();
    let gates: Vec<Gate> = (0..l).map(|k| t.gate(k)).collect();
    let next_gate = |i: usize| {
        (1..l).map(|k| (i + k) % l).find(|&j| gates[j] != Gate::Pass).expect("a cycle with a corner has two")
    };
    // Case 1: a flip S followed (past passing cells) by a corner L(a, b). Set out(L) = b, tile
    // round to S, then give out(S) a colour other than in(S) and a.
    let case1 = (0..l).find(|&i| gates[i] == Gate::Flip && matches!(gates[next_gate(i)], Gate::Corner { .. }));
    if let Some(i) = case1 {
        let j = next_gate(i);
        let Gate::Corner { a, b } = gates[j] else { unreachable!() };
        t.set_out(j, b);
        t.run(j + 1, i);
        let c = t.in_color(i);
        let out = t.color_avoiding(&[c, a]);
        t.set_out(i, out);
        t.run(i + 1, j);
        return;
    }
    // Case 2: no flips; consecutive corners L(a, b), L(c, d) with b ≠ c. Set out(L(c, d)) = d,
    // tile round to L(a, b), then choose its outgoing colour by what arrives.
    let case2 = (0..l).find_map(|i| match (gates[i], gates[next_gate(i)]) {
        (Gate::Corner { a, b }, Gate::Corner { a: c, b: d }) if b != c => Some((i, a, b, c, d)),
        _ => None,
    });
    if let Some((i, a, b, c, d)) = case2 {
        let j = next_gate(i);
        t.set_out(j, d);
        t.run(j + 1, i);
        let out = if t.in_color(i) == a { t.color_avoiding(&[b, c]) } else { b };
        t.set_out(i, out);
        t.run(i + 1, j);
        return;
    }
    // Case 3: corners L(a1, a2), L(a2, a3), …, L(am, a1), m even. Setting in = a_i at one corner
    // makes every other corner take `in = a`, and the last outgoing colour is a1 again.
    let i = (0..l).find(|&k| gates[k] != Gate::Pass).expect("a cycle with a corner");
    let Gate::Corner { a, .. } = gates[i] else { unreachable!("case 1 covers flips") };
    let e = t.grid.edge_index(cycle[i], t.sides[i].0);
    t.grid.edge[e] = a;
    t.run(i, i + l - 1);
}
