//! The CLI's enumerated options: each mirrors a library enum variant for variant, with its help
//! text, so that the library needs no argument parser (as ripgrep keeps its flags out of its
//! library crates).

use wangfab::density::{InputValues, RangeMode};
use wangfab::export::fab::Page;
use wangfab::gpu::DeviceChoice;
use wangfab::tileset::generate::Generator;
use wangfab::tiling::{Objective, Order};

/// Declares `$arg`, a `clap::ValueEnum` with `$lib`'s variants, and the conversions both ways.
macro_rules! mirror {
    ($(#[$meta:meta])* $arg:ident => $lib:ident { $($(#[$vmeta:meta])* $v:ident),+ $(,)? }) => {
        $(#[$meta])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
        pub enum $arg {
            $($(#[$vmeta])* $v),+
        }

        impl From<$arg> for $lib {
            fn from(a: $arg) -> $lib {
                match a {
                    $($arg::$v => $lib::$v),+
                }
            }
        }

        impl From<$lib> for $arg {
            fn from(l: $lib) -> $arg {
                match l {
                    $($lib::$v => $arg::$v),+
                }
            }
        }
    };
}

mirror! {
    /// Where the kernels run (`--device`).
    DeviceArg => DeviceChoice {
        /// A hardware GPU when there is one, the CPU path otherwise.
        Auto,
        /// The GPU adapter, a software one (lavapipe) included; an error when there is none.
        Gpu,
        /// The CPU path (rayon).
        Cpu,
    }
}

mirror! {
    /// How field values become target densities (`--range`).
    RangeArg => RangeMode {
        /// Map [0, 1] linearly onto the tile set's density range.
        Linear,
        /// Keep values, clamped into the tile set's density range.
        Clamp,
    }
}

mirror! {
    /// What the input's values mean (`--values`).
    ValuesArg => InputValues {
        /// `.npy` and 16-bit grayscale PNG are density fields, everything else images.
        Auto,
        /// Luminance: density = 1 - value.
        Luminance,
        /// The values are densities in [0, 1].
        Density,
    }
}

mirror! {
    /// What the tiler minimises at the elementary level (`--objective`).
    ObjectiveArg => Objective {
        /// The mean |target - density| over cells (the paper's).
        Cell,
        /// The mean |G_sigma * (target - density)|: the error seen from a distance.
        Perceived,
    }
}

mirror! {
    /// The order in which a level visits its superpixels (`--order`).
    OrderArg => Order {
        /// Superpixels with the smallest best error first (ties in raster order).
        BestFirst,
        /// Rows top to bottom, left to right.
        Raster,
    }
}

mirror! {
    /// Which k x k generator builds combined tiles (`--generator`).
    GeneratorArg => Generator {
        /// Exact for E_avg and E_max, then local refinement of Eq. 1.
        Exact,
        /// The paper's replacement search (density-first fill, rising threshold, 50 restarts).
        Paper,
    }
}

mirror! {
    /// Paper of the assembly guide (`--page`).
    PageArg => Page {
        A4,
        A3,
    }
}
