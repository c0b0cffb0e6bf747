//! The resources that alternate from one iteration to the next. Each iteration writes one of
//! the two G-buffers and reads the other as the previous iteration's surfaces, so each dispatch
//! has one set of bind groups per G-buffer. An iteration's [`Parity`] says which of a
//! [`PingPong`] pair is its own and which its predecessor's; the parity alternates every
//! iteration, across the tiles' iterations and, where a render reuses the previous one's
//! history, across frames (the next render's first iteration goes on from the last one's).

/// Which of a [`PingPong`] pair an iteration writes: the even or the odd one.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct Parity {
    odd: bool,
}

impl Parity {
    pub const EVEN: Parity = Parity { odd: false };
    pub const ODD: Parity = Parity { odd: true };

    /// The parity of the iteration `iterations` after one of this parity.
    pub fn after(self, iterations: u32) -> Parity {
        Parity {
            odd: self.odd ^ (iterations % 2 == 1),
        }
    }

    /// The other parity: the previous (and the next) iteration's.
    pub fn other(self) -> Parity {
        self.after(1)
    }
}

/// A pair of resources, one per [`Parity`]: an iteration uses its
/// [`current`](Self::current) one, and the [`previous`](Self::previous) one is what the
/// iteration before it used (and wrote).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PingPong<T> {
    even: T,
    odd: T,
}

impl<T> PingPong<T> {
    pub fn new(even: T, odd: T) -> Self {
        Self { even, odd }
    }

    /// The pair of `make`'s results for the even parity, then the odd one; the first error,
    /// if any.
    pub fn try_from_fn<E>(mut make: impl FnMut(Parity) -> Result<T, E>) -> Result<Self, E> {
        Ok(Self::new(make(Parity::EVEN)?, make(Parity::ODD)?))
    }

    /// The resource of an iteration of parity `parity`.
    pub fn current(&self, parity: Parity) -> &T {
        if parity.odd {
            &self.odd
        } else {
            &self.even
        }
    }

    /// The resource of the iteration before one of parity `parity`.
    pub fn previous(&self, parity: Parity) -> &T {
        self.current(parity.other())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parity_alternates_every_iteration() {
        assert_eq!(Parity::default(), Parity::EVEN);
        assert_eq!(Parity::EVEN.after(0), Parity::EVEN);
        assert_eq!(Parity::EVEN.after(1), Parity::ODD);
        assert_eq!(Parity::EVEN.after(2), Parity::EVEN);
        assert_eq!(Parity::ODD.after(3), Parity::EVEN);
        assert_eq!(Parity::ODD.other(), Parity::EVEN);
        // A render of n iterations leaves the next one where n more would from the start.
        for (a, b) in [(3, 4), (1, 1), (6, 5)] {
            assert_eq!(Parity::ODD.after(a).after(b), Parity::ODD.after(a + b));
        }
    }

    #[test]
    fn an_iteration_reads_what_the_one_before_it_used() {
        let pair = PingPong::new("even", "odd");
        assert_eq!(*pair.current(Parity::EVEN), "even");
        assert_eq!(*pair.current(Parity::ODD), "odd");
        for parity in [Parity::EVEN, Parity::ODD] {
            assert_eq!(pair.previous(parity.after(1)), pair.current(parity));
        }
        let made: PingPong<Parity> = PingPong::try_from_fn(Ok::<_, ()>).unwrap();
        assert_eq!(made, PingPong::new(Parity::EVEN, Parity::ODD));
        let failed = PingPong::try_from_fn(|p| if p == Parity::ODD { Err(p) } else { Ok(p) });
        assert_eq!(failed, Err(Parity::ODD));
    }
}
