//! `UTM LAT a LON b` points: latitude and longitude (decimal degrees, east
//! and north positive) to Universal Transverse Mercator metres, on the
//! Clarke 1866 ellipsoid MissionLab uses, by Snyder's series (Map
//! Projections -- A Working Manual, USGS 1987, eqs. 8-9 and 8-10). Each
//! point takes the central meridian of its own 6-degree zone and, as in
//! MissionLab, no false northing south of the equator; only differences
//! between points matter once ORIGIN is subtracted.

/// Clarke 1866 semi-axes, metres.
const A: f64 = 6_378_206.4;
const B: f64 = 6_356_583.8;
/// UTM's scale on the central meridian.
const K0: f64 = 0.9996;

/// (easting, northing) in metres; easting includes the 500 km false easting.
pub fn from_lat_lon(lat_deg: f64, lon_deg: f64) -> (f64, f64) {
    let zone = ((lon_deg + 180.0) / 6.0).floor().clamp(0.0, 59.0);
    let central = (zone * 6.0 - 177.0).to_radians();
    let (x, y) = transverse_mercator(lat_deg.to_radians(), lon_deg.to_radians(), central, A, B);
    (x + 500_000.0, y)
}

/// Snyder's forward ellipsoidal transverse Mercator (origin latitude 0).
fn transverse_mercator(phi: f64, lam: f64, lam0: f64, a: f64, b: f64) -> (f64, f64) {
    let e2 = (a * a - b * b) / (a * a);
    let ep2 = e2 / (1.0 - e2);
    let (s, c) = phi.sin_cos();
    let n = a / (1.0 - e2 * s * s).sqrt();
    let t = (s / c).powi(2);
    let cc = ep2 * c * c;
    let aa = (lam - lam0) * c;
    let (e4, e6) = (e2 * e2, e2 * e2 * e2);
    let m = a
        * ((1.0 - e2 / 4.0 - 3.0 * e4 / 64.0 - 5.0 * e6 / 256.0) * phi
            - (3.0 * e2 / 8.0 + 3.0 * e4 / 32.0 + 45.0 * e6 / 1024.0) * (2.0 * phi).sin()
            + (15.0 * e4 / 256.0 + 45.0 * e6 / 1024.0) * (4.0 * phi).sin()
            - (35.0 * e6 / 3072.0) * (6.0 * phi).sin());
    let x = K0
        * n
        * (aa
            + (1.0 - t + cc) * aa.powi(3) / 6.0
            + (5.0 - 18.0 * t + t * t + 72.0 * cc - 58.0 * ep2) * aa.powi(5) / 120.0);
    let y = K0
        * (m + n
            * (s / c)
            * (aa * aa / 2.0
                + (5.0 - t + 9.0 * cc + 4.0 * cc * cc) * aa.powi(4) / 24.0
                + (61.0 - 58.0 * t + t * t + 600.0 * cc - 330.0 * ep2) * aa.powi(6) / 720.0));
    (x, y)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Snyder's worked example (p. 269): Clarke 1866, 40.5 N 73.5 W,
    /// central meridian 75 W: x = 127,106.5 m, y = 4,484,124.4 m.
    #[test]
    fn snyders_worked_example() {
        let (x, y) = transverse_mercator(
            40.5f64.to_radians(),
            (-73.5f64).to_radians(),
            (-75.0f64).to_radians(),
            A,
            B,
        );
        assert!((x - 127_106.5).abs() < 0.5, "x = {x}");
        assert!((y - 4_484_124.4).abs() < 0.5, "y = {y}");
        // The same point through the zone rule: zone 18, central meridian 75 W.
        let (e, n) = from_lat_lon(40.5, -73.5);
        assert!((e - 627_106.5).abs() < 0.5 && (n - y).abs() < 1e-6);
    }

    /// A ten-thousandth of a degree of latitude is about 11.09 m on the
    /// ground at 35 N (the meridian's radius of curvature there, from the
    /// ellipsoid directly), times the central scale 0.9996 near the meridian.
    #[test]
    fn small_steps_are_metres_on_the_ground() {
        let (x0, y0) = from_lat_lon(35.0, 87.0);
        let (x1, y1) = from_lat_lon(35.0001, 87.0);
        let e2 = (A * A - B * B) / (A * A);
        let s = 35.0001f64.to_radians().sin();
        let rho = A * (1.0 - e2) / (1.0 - e2 * s * s).powf(1.5);
        let want = K0 * rho * 0.0001f64.to_radians();
        assert!((x1 - x0).abs() < 1e-6);
        assert!(((y1 - y0) - want).abs() < 1e-3, "{} vs {want}", y1 - y0);
    }
}
