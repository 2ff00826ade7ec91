//! Times as the step makes them. Every time of a mission is a whole number
//! of steps, t = step x dt, but the float product carries noise (3804 x
//! 0.1 = 380.40000000000003). Every time forage writes -- reports, CSV
//! files, saved sessions, captions -- is rounded to the decimals of `dt`
//! (0.1 s: one, 0.05 s: two), which is the shortest decimal of that time.

/// The decimals `dt` has when written shortest (0.1 -> 1, 0.05 -> 2,
/// 1.0 -> 0, 0.125 -> 3), at most 15 (beyond that a time is kept as is).
pub fn decimals(dt: f64) -> u32 {
    if !dt.is_finite() {
        return MAX_DECIMALS;
    }
    // Rust writes a float as its shortest round-trip decimal, never in
    // exponent form.
    let s = format!("{}", dt.abs());
    s.split_once('.')
        .map_or(0, |(_, frac)| frac.len() as u32)
        .min(MAX_DECIMALS)
}

const MAX_DECIMALS: u32 = 15;

/// `t` rounded to `dt`'s decimals: the float nearest the decimal the
/// step makes (`round(3804.0 * 0.1, 0.1) == 380.4`).
pub fn round(t: f64, dt: f64) -> f64 {
    let d = decimals(dt);
    if d >= MAX_DECIMALS || !t.is_finite() {
        return t;
    }
    let p = 10f64.powi(d as i32);
    // An integer over a power of ten is rounded once, to the nearest float.
    let r = (t * p).round() / p;
    if r.is_finite() {
        r
    } else {
        t
    }
}

/// `t` in seconds as text with `dt`'s decimals (at least one): `60.0`,
/// `60.05`.
pub fn format(t: f64, dt: f64) -> String {
    format!("{:.*}", decimals(dt).max(1) as usize, t)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimals_are_those_of_the_shortest_decimal() {
        assert_eq!(decimals(0.1), 1);
        assert_eq!(decimals(0.05), 2);
        assert_eq!(decimals(1.0), 0);
        assert_eq!(decimals(2.5), 1);
        assert_eq!(decimals(0.125), 3);
        assert_eq!(decimals(1e-7), 7);
        assert_eq!(decimals(1.0 / 3.0), 15);
        assert_eq!(decimals(f64::NAN), 15);
    }

    #[test]
    fn every_step_time_rounds_to_its_shortest_decimal() {
        // Against an independent computation: the decimal text of
        // step x dt built from integers, parsed back.
        for (dt, digits) in [(0.1, 1), (0.05, 2), (0.2, 1), (0.025, 3), (1.0, 0)] {
            let units = (dt * 10f64.powi(digits)).round() as u64;
            for step in (0..200_000u64).step_by(7) {
                let n = step * units;
                let p = 10u64.pow(digits as u32);
                let text = format!("{}.{:0w$}", n / p, n % p, w = digits as usize);
                let want: f64 = text.parse().unwrap();
                assert_eq!(round(step as f64 * dt, dt), want, "{step} x {dt}");
            }
        }
        assert_eq!(round(3804.0 * 0.1, 0.1), 380.4);
        assert_eq!(format!("{}", round(3804.0 * 0.1, 0.1)), "380.4");
        // Summed times too: 4054 additions of 0.1.
        let mut t = 0.0;
        for _ in 0..4054 {
            t += 0.1;
        }
        assert_eq!(round(t, 0.1), 405.4);
        assert_eq!(round(f64::INFINITY, 0.1), f64::INFINITY);
        assert_eq!(round(1e308, 0.1), 1e308);
        assert_eq!(round(0.1 / 3.0, 1.0 / 3.0), 0.1 / 3.0);
    }

    #[test]
    fn formatted_times_keep_at_least_one_decimal() {
        assert_eq!(format(60.0, 0.1), "60.0");
        assert_eq!(format(60.05, 0.05), "60.05");
        assert_eq!(format(60.0, 1.0), "60.0");
    }
}
