//! Brick Wang tiling with constrained boundary (Derouet-Jourdan, Kaji, Mizoguchi).
