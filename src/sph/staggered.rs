//! f32 arrays (the pair loop's) whose first elements sit at different offsets within a 4 KiB page.
//!
//! The pair loop streams a dozen arrays at the same indices: positions, velocities, density,
//! volume, P/ρ², sound speed, and the sums it adds into. Arrays this large (the 3D obstacle
//! case's 263,659 particles make 1 MB each in f32; a 2D dam break's 23,000 made 184 kB in
//! f64 and make 92 kB in f32, below glibc's first mapping threshold of 128 KiB) are mapped by
//! glibc's allocator one by one and then all start 16 B into a page, so element k of every array falls in the same set of an 8-way L1
//! cache (more than 8 streams evict each other) and a load 4 KiB from a pending store to
//! another array waits on it ("4K aliasing"). Whether they are mapped that way depends on the
//! allocations and frees before them (glibc raises its mapping threshold when a mapped chunk
//! is freed), so an unrelated change could cost the 2D dam break 30 % (measured on the 2-core
//! EPYC: 4.1–5.3 s against 3.2–3.5 s with `MALLOC_MMAP_THRESHOLD_` set high, which keeps every
//! allocation off page boundaries). A [`Staggered`] array is placed, whatever its allocation,
//! so that its first element sits [`STRIDE`] · colour bytes into a page; arrays read together
//! get different colours.

/// Page size the offsets are spread over (bytes).
pub const PAGE: usize = 4096;
/// Distance between the starts of two colours within a page (bytes): two cache lines, so
/// that arrays walked in step stay in different L1 sets even a few lines apart.
pub const STRIDE: usize = 128;
/// Colours available: 32 (the pair data and the sums use 30).
pub const COLOURS: u8 = (PAGE / STRIDE) as u8;
/// Elements allocated beyond the capacity asked for, to move the start anywhere in a page.
const SLACK: usize = PAGE / std::mem::size_of::<f32>();
/// Arrays shorter than this (64 KiB) are not placed: the allocator takes them from its heap
/// at no particular offset (glibc maps only chunks of 128 KiB and more), and the slack would be
/// a large part of them.
pub const PLACED_FROM: usize = 16384;

/// A growable array of f32 whose element 0 sits at `colour · STRIDE` bytes mod [`PAGE`].
/// It derefs to the slice of its `len` elements; the buffer around them is allocated and
/// initialised (to zero) when it grows, never inside a step once warm.
#[derive(Debug, Clone, Default)]
pub struct Staggered {
    /// The whole allocation, initialised, `SLACK` longer than the capacity (from
    /// [`PLACED_FROM`] elements on).
    buf: Vec<f32>,
    /// Index in `buf` of element 0.
    off: usize,
    len: usize,
    colour: u8,
}

impl Staggered {
    /// An empty array of this colour (taken mod [`COLOURS`]).
    pub const fn new(colour: u8) -> Self {
        Self {
            buf: Vec::new(),
            off: 0,
            len: 0,
            colour: colour % COLOURS,
        }
    }

    /// The index in `buf` where element 0 must sit for this array's colour.
    fn offset_in(&self, buf: &[f32]) -> usize {
        let target = self.colour as usize * STRIDE;
        let at = buf.as_ptr() as usize % PAGE;
        (target + PAGE - at) % PAGE / std::mem::size_of::<f32>()
    }

    /// Elements the array can hold without moving.
    pub fn capacity(&self) -> usize {
        self.room()
    }

    /// Elements from element 0 to the end of the buffer.
    fn room(&self) -> usize {
        self.buf.len().saturating_sub(self.off)
    }

    /// Moves to a buffer of `cap` elements (and the slack, from [`PLACED_FROM`] on), keeping
    /// the elements.
    fn reallocate(&mut self, cap: usize) {
        let placed = cap >= PLACED_FROM;
        let buf = vec![0.0; if placed { cap + SLACK } else { cap }];
        let off = if placed { self.offset_in(&buf) } else { 0 };
        let mut new = Self {
            buf,
            off,
            len: self.len,
            colour: self.colour,
        };
        new.buf[off..off + self.len].copy_from_slice(self);
        *self = new;
    }

    /// Makes room for `len` elements, exactly (no growth beyond).
    pub fn reserve_exact(&mut self, len: usize) {
        if len > self.room() {
            self.reallocate(len);
        }
    }

    /// Sets the length to `len`, new elements to `value`. Grows as `Vec::resize` does (to at
    /// least twice the old capacity), so that one-at-a-time growth stays linear.
    pub fn resize(&mut self, len: usize, value: f32) {
        if len > self.room() {
            let old = self.room();
            self.reallocate(if old == 0 { len } else { len.max(2 * old) });
        }
        if len > self.len {
            self.buf[self.off + self.len..self.off + len].fill(value);
        }
        self.len = len;
    }

    /// Length 0, capacity kept.
    pub fn clear(&mut self) {
        self.len = 0;
    }

    /// Shortens to `len` (no effect if already shorter).
    pub fn truncate(&mut self, len: usize) {
        self.len = self.len.min(len);
    }

    /// Appends `value`.
    pub fn push(&mut self, value: f32) {
        self.resize(self.len + 1, value);
    }

    /// Frees the buffer.
    pub fn free(&mut self) {
        *self = Self::new(self.colour);
    }

    /// Heap bytes held.
    pub fn heap_bytes(&self) -> usize {
        self.buf.capacity() * std::mem::size_of::<f32>()
    }
}

impl std::ops::Deref for Staggered {
    type Target = [f32];
    #[inline(always)]
    fn deref(&self) -> &[f32] {
        // SAFETY: off + len ≤ buf.len() is kept by every method that changes them.
        unsafe { self.buf.get_unchecked(self.off..self.off + self.len) }
    }
}

impl std::ops::DerefMut for Staggered {
    #[inline(always)]
    fn deref_mut(&mut self) -> &mut [f32] {
        // SAFETY: as in `deref`.
        unsafe { self.buf.get_unchecked_mut(self.off..self.off + self.len) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn start(a: &Staggered) -> usize {
        a.as_ptr() as usize % PAGE
    }

    /// Every colour's element 0 sits at its offset in a page, through growth (contents kept),
    /// truncation and refilling.
    #[test]
    fn each_colour_starts_at_its_offset_and_keeps_its_elements() {
        for colour in [0u8, 1, 7, 29, 31, 40] {
            let want = (colour % COLOURS) as usize * STRIDE;
            let mut a = Staggered::new(colour);
            a.resize(1000, 2.0);
            assert_eq!(a.heap_bytes(), 1000 * 4, "short arrays are not placed");
            a[999] = 5.0;
            a.resize(100_000, 3.0);
            assert_eq!(start(&a), want, "colour {colour} grown");
            assert_eq!((a[0], a[999], a[1000], a[99_999]), (2.0, 5.0, 3.0, 3.0));
            assert!(a.capacity() >= 100_000);
            a.truncate(10);
            a.push(7.0);
            assert_eq!((a.len(), a[10]), (11, 7.0));
            a.clear();
            a.resize(50_000, 1.0);
            assert_eq!(start(&a), want, "colour {colour} cleared and refilled");
            assert!(a.iter().all(|&v| v == 1.0));
        }
    }

    /// Growth one element at a time reallocates a logarithmic number of times, as a Vec does.
    #[test]
    fn push_grows_geometrically() {
        let mut a = Staggered::new(3);
        let mut moves = 0;
        let mut last = a.capacity();
        for k in 0..100_000 {
            a.push(k as f32);
            if a.capacity() != last {
                moves += 1;
                last = a.capacity();
            }
        }
        assert!(moves < 20, "{moves} reallocations");
        assert_eq!(a[77_777], 77_777.0);
    }

    /// `reserve_exact` allocates what is asked and the slack, no more.
    #[test]
    fn reserve_exact_is_exact() {
        let mut a = Staggered::new(5);
        a.reserve_exact(20_000);
        assert!(a.capacity() >= 20_000);
        assert_eq!(a.heap_bytes(), (20_000 + SLACK) * 4);
        assert_eq!(a.as_ptr() as usize % PAGE, 5 * STRIDE);
        a.free();
        assert_eq!(a.heap_bytes(), 0);
    }
}
