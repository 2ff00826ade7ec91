//! The dissertation's published numbers: Tables 4.6-4.9 (per-robot
//! foraging times and Total for both teams of E1-E4) and Table 4.10 (E5's
//! "Total Time" per team size).

/// The dissertation's numbers: per-robot foraging times and Total.
pub struct Published {
    pub id: &'static str,
    pub table: &'static str,
    pub figure: &'static str,
    pub what: &'static str,
    pub hom: &'static [f64],
    pub hom_total: f64,
    pub het: &'static [f64],
    pub het_total: f64,
    /// The dissertation's claim: true = homogeneous faster.
    pub hom_faster: bool,
}

pub const PUBLISHED: [Published; 4] = [
    Published {
        id: "E1",
        table: "4.6",
        figure: "4.13",
        what: "2 robots, 12 red + 8 green pucks, one home",
        hom: &[68.132, 61.205],
        hom_total: 129.337,
        het: &[69.55, 68.473],
        het_total: 138.023,
        hom_faster: true,
    },
    Published {
        id: "E2",
        table: "4.7",
        figure: "4.14",
        what: "3 robots, 12/8/7 pucks of mixed sizes, one home",
        hom: &[57.29, 53.52, 49.79],
        hom_total: 160.60,
        het: &[40.16, 65.64, 58.70],
        het_total: 164.50,
        hom_faster: true,
    },
    Published {
        id: "E3",
        table: "4.8",
        figure: "4.15",
        what: "3 robots, 12/8/7 pucks of mixed sizes, one home per colour",
        hom: &[67.772, 67.375, 73.614],
        hom_total: 208.761,
        het: &[77.749, 41.454, 62.124],
        het_total: 181.327,
        hom_faster: false,
    },
    Published {
        id: "E4",
        table: "4.9",
        figure: "4.16",
        what: "6 robots, 24/16/14 pucks, one home per colour",
        hom: &[79.86, 84.65, 80.12, 51.06, 96.03, 77.20],
        hom_total: 468.93,
        het: &[55.99, 76.81, 57.55, 50.10, 72.78, 51.70],
        het_total: 364.93,
        hom_faster: false,
    },
];

/// Table 4.10: team size and "Total Time".
pub const PUBLISHED_E5: [(u64, f64); 6] = [
    (3, 197.85),
    (4, 185.37),
    (5, 183.24),
    (6, 174.42),
    (7, 189.23),
    (8, 197.49),
];
