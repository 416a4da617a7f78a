//! The colours of all unit edges of a `cols x rows` grid, border edges included.

#[derive(Clone, Debug, PartialEq, Eq)]
pub struct EdgeGrid {
    pub cols: usize,
    pub rows: usize,
    /// Horizontal edges, `(rows + 1) x cols`: `h[r * cols + c]` is the north edge of cell (c, r).
    pub h: Vec<u8>,
    /// Vertical edges, `rows x (cols + 1)`: `v[r * (cols + 1) + c]` is the west edge of cell (c, r).
    pub v: Vec<u8>,
}

impl EdgeGrid {
    pub fn new(cols: usize, rows: usize) -> Self {
        EdgeGrid { cols, rows, h: vec![0; (rows + 1) * cols], v: vec![0; rows * (cols + 1)] }
    }

    /// Edge colours (north, east, south, west) of cell (c, r).
    #[inline]
    pub fn tuple(&self, c: usize, r: usize) -> [u8; 4] {
        let vr = r * (self.cols + 1) + c;
        [self.h[r * self.cols + c], self.v[vr + 1], self.h[(r + 1) * self.cols + c], self.v[vr]]
    }
}
