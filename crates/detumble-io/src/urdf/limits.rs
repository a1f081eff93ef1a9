//! The limits every URDF is held to, in one place so the scan, the builder, the tests and the
//! documentation agree. Each is generous for any real robot and far from where the loader or the
//! dynamics would break (stack overflow, memory, overflow to `inf`, a NaN in a matrix).

/// Largest URDF file, bytes (4 MiB). The shipped models are 2-5 KiB; a 1,000-joint chain with
/// visuals, collisions and limits is about 1 MiB. The file is read through a `take` of this
/// size, so not even a never-ending input (`/dev/zero`, a pipe) is read further. Every load of
/// a file this large stays under a second (fuzz/README.md has the measurements: at 16 MiB a
/// comment, whitespace or one long attribute took 1.2-2.8 s).
pub const MAX_URDF_BYTES: usize = 4 << 20;

/// Deepest element nesting. URDF itself needs 5 (`robot > link > visual > material > color`);
/// vendor extensions inside `<gazebo>` rarely exceed 10. urdf-rs parses recursively and
/// overflows the stack in the thousands; 64 keeps far from that.
pub const MAX_DEPTH: usize = 64;

/// Most elements of any kind in one file: about 100 per link at the joint limit.
pub const MAX_ELEMENTS: usize = 100_000;

/// Most XML namespace declarations (`xmlns:x="..."`) in scope at any element. URDF uses none;
/// xacro leftovers and vendor extensions a handful. Both xml-rs and urdf-rs copy every
/// namespace in scope into every element they read, so the cost is elements × declarations:
/// 40,000 declarations on `<robot>` took 3 s, the 800,000 that fit in 16 MiB 28 s.
pub const MAX_NAMESPACES: usize = 64;

/// Most `<joint>` elements (fixed ones included). The dynamics work on dense (6+n)×(6+n)
/// matrices, so the cost of `inspect` grows as n³; 1,000 joints still take seconds.
pub const MAX_JOINTS: usize = 1_000;

/// Most `<link>` elements: a tree of [`MAX_JOINTS`] joints has one link more.
pub const MAX_LINKS: usize = MAX_JOINTS + 1;

/// Longest link or joint name, bytes (names are quoted in messages and reports).
pub const MAX_NAME_BYTES: usize = 256;

/// Heaviest body, kg. The ISS is 4.2e5 kg.
pub const MAX_MASS_KG: f64 = 1e9;

/// Lightest body that is not a massless marker (mass 0), kg: one microgram. Lighter masses only
/// appear by mistake and make the mass matrix singular in double precision.
pub const MIN_MASS_KG: f64 = 1e-9;

/// Largest position or size, m. The ISS is 109 m across.
pub const MAX_LENGTH_M: f64 = 1e4;

/// Largest inertia tensor entry, kg m²: [`MAX_MASS_KG`] at [`MAX_LENGTH_M`].
pub const MAX_INERTIA_KG_M2: f64 = MAX_MASS_KG * MAX_LENGTH_M * MAX_LENGTH_M;

/// Shortest joint axis before normalisation; the model builder refuses the same.
pub(crate) const MIN_AXIS_NORM: f64 = 1e-9;
