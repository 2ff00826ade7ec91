//! Assignment problems for the joint strategies (`auction`, `optimal`):
//! persons (idle robots) and objects (free pucks), a benefit for every
//! pair the person may take, and the option of staying unassigned (benefit
//! 0). Three solvers: the sequential greedy auction, Bertsekas's auction
//! with epsilon complementary slackness, and the Hungarian method (exact).
//! Pure functions of their input; ties go to the lower index.

/// One allowed pair: person `person` may take object `object` for `benefit`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Arc {
    pub person: usize,
    pub object: usize,
    pub benefit: f64,
}

/// An assignment problem. Pairs with a benefit of 0 or less are never
/// worth taking (staying unassigned is worth 0) and are ignored.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Problem {
    pub persons: usize,
    pub objects: usize,
    pub arcs: Vec<Arc>,
}

/// Each person's object, if any.
pub type Assignment = Vec<Option<usize>>;

impl Problem {
    /// The total benefit of `a`, or `None` if it uses a pair that is not an
    /// arc or gives one object to two persons.
    pub fn value(&self, a: &Assignment) -> Option<f64> {
        let mut used = vec![false; self.objects];
        let mut total = 0.0;
        for (i, o) in a.iter().enumerate() {
            let Some(j) = *o else { continue };
            if std::mem::replace(used.get_mut(j)?, true) {
                return None;
            }
            total += self
                .arcs
                .iter()
                .filter(|e| e.person == i && e.object == j)
                .map(|e| e.benefit)
                .fold(None, |m: Option<f64>, b| Some(m.map_or(b, |m| m.max(b))))?;
        }
        Some(total)
    }

    fn positive(&self) -> impl Iterator<Item = &Arc> {
        self.arcs.iter().filter(|e| e.benefit > 0.0)
    }
}

/// Sequential single-item greedy auction: the best remaining bid wins, its
/// person and object leave the market, repeat. At least half the optimum
/// (Gerkey & Mataric 2004, after Avis 1983). O(arcs log arcs).
pub fn greedy(p: &Problem) -> Assignment {
    let mut arcs: Vec<&Arc> = p.positive().collect();
    arcs.sort_by(|a, b| {
        b.benefit
            .total_cmp(&a.benefit)
            .then(a.person.cmp(&b.person))
            .then(a.object.cmp(&b.object))
    });
    let mut out = vec![None; p.persons];
    let mut taken = vec![false; p.objects];
    for e in arcs {
        if out[e.person].is_none() && !taken[e.object] {
            out[e.person] = Some(e.object);
            taken[e.object] = true;
        }
    }
    out
}

/// Bertsekas's (forward, Gauss-Seidel) auction with bid increment
/// `epsilon` > 0. Each person also has a private "stay idle" object of
/// benefit 0, so the problem may be asymmetric. The result is within
/// persons * epsilon of the optimum; with integer benefits and epsilon <
/// 1/persons it is optimal (Bertsekas 1988). Also returns how many bids
/// each person made (its messages).
pub fn bertsekas(p: &Problem, epsilon: f64) -> (Assignment, Vec<u64>) {
    assert!(epsilon > 0.0, "the auction needs epsilon > 0");
    let n = p.persons;
    let mut by_person: Vec<Vec<(usize, f64)>> = vec![Vec::new(); n];
    for e in p.positive() {
        by_person[e.person].push((e.object, e.benefit));
    }
    for v in &mut by_person {
        v.sort_by_key(|&(o, _)| o);
    }
    let mut price = vec![0.0f64; p.objects];
    let mut owner: Vec<Option<usize>> = vec![None; p.objects];
    let mut out: Assignment = vec![None; n];
    let mut bids = vec![0u64; n];
    // Persons in the queue are unassigned and not resting on their idle object.
    let mut queue: std::collections::VecDeque<usize> = (0..n).collect();
    while let Some(i) = queue.pop_front() {
        // Best and second-best net value; the idle object (net value 0,
        // its price never rises: only its person could bid on it, and a
        // person on it never leaves) is always an option.
        let (mut best, mut best_v, mut second_v) = (None, 0.0f64, f64::NEG_INFINITY);
        for &(j, a) in &by_person[i] {
            let v = a - price[j];
            if v > best_v {
                second_v = best_v;
                best_v = v;
                best = Some(j);
            } else if v > second_v {
                second_v = v;
            }
        }
        let Some(j) = best else {
            continue; // idle: every object costs more than it is worth
        };
        bids[i] += 1;
        price[j] += best_v - second_v + epsilon;
        if let Some(k) = owner[j].replace(i) {
            out[k] = None;
            queue.push_back(k);
        }
        out[i] = Some(j);
    }
    (out, bids)
}

/// The optimal assignment (maximum total benefit), by the Hungarian method
/// with potentials (Kuhn 1955, Munkres 1957; the O(n^2 m) shortest
/// augmenting path form). Objects that no arc names are dropped first, and
/// every person gets a private idle column of benefit 0.
pub fn hungarian(p: &Problem) -> Assignment {
    let n = p.persons;
    if n == 0 {
        return Vec::new();
    }
    // Compact the objects that appear in positive arcs.
    let mut index = vec![usize::MAX; p.objects];
    let mut objects = Vec::new();
    for e in p.positive() {
        if index[e.object] == usize::MAX {
            index[e.object] = objects.len();
            objects.push(e.object);
        }
    }
    let m = objects.len() + n; // real columns, then one idle column per person
    let scale: f64 = p.positive().map(|e| e.benefit).sum::<f64>() + 1.0;
    let forbidden = 4.0 * scale;
    // cost[i][j] = -benefit (minimise); forbidden where no arc.
    let mut cost = vec![forbidden; n * m];
    for e in p.positive() {
        let c = &mut cost[e.person * m + index[e.object]];
        *c = c.min(-e.benefit);
    }
    for i in 0..n {
        cost[i * m + objects.len() + i] = 0.0;
    }
    // 1-based potentials u (rows), v (columns); way[j] = previous column.
    let mut u = vec![0.0f64; n + 1];
    let mut v = vec![0.0f64; m + 1];
    let mut row_of = vec![0usize; m + 1]; // column j -> row (1-based; 0 = none)
    let mut way = vec![0usize; m + 1];
    for i in 1..=n {
        row_of[0] = i;
        let mut j0 = 0;
        let mut minv = vec![f64::INFINITY; m + 1];
        let mut used = vec![false; m + 1];
        loop {
            used[j0] = true;
            let i0 = row_of[j0];
            let (mut delta, mut j1) = (f64::INFINITY, 0);
            for j in 1..=m {
                if !used[j] {
                    let cur = cost[(i0 - 1) * m + (j - 1)] - u[i0] - v[j];
                    if cur < minv[j] {
                        minv[j] = cur;
                        way[j] = j0;
                    }
                    if minv[j] < delta {
                        delta = minv[j];
                        j1 = j;
                    }
                }
            }
            for j in 0..=m {
                if used[j] {
                    u[row_of[j]] += delta;
                    v[j] -= delta;
                } else {
                    minv[j] -= delta;
                }
            }
            j0 = j1;
            if row_of[j0] == 0 {
                break;
            }
        }
        loop {
            let j1 = way[j0];
            row_of[j0] = row_of[j1];
            j0 = j1;
            if j0 == 0 {
                break;
            }
        }
    }
    let mut out = vec![None; n];
    for j in 1..=objects.len() {
        let i = row_of[j];
        if i > 0 && cost[(i - 1) * m + (j - 1)] < forbidden {
            out[i - 1] = Some(objects[j - 1]);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn problem(persons: usize, objects: usize, arcs: &[(usize, usize, f64)]) -> Problem {
        Problem {
            persons,
            objects,
            arcs: arcs
                .iter()
                .map(|&(person, object, benefit)| Arc {
                    person,
                    object,
                    benefit,
                })
                .collect(),
        }
    }

    #[test]
    fn greedy_takes_the_best_bid_first_and_can_lose_half() {
        // Person 0 values both objects; person 1 only object 0. Greedy gives
        // object 0 to person 0 (3 > 2): total 3; the optimum is 2 + 2 = 4.
        let p = problem(2, 2, &[(0, 0, 3.0), (0, 1, 2.0), (1, 0, 2.0)]);
        assert_eq!(greedy(&p), vec![Some(0), None]);
        assert_eq!(p.value(&greedy(&p)), Some(3.0));
        assert_eq!(hungarian(&p), vec![Some(1), Some(0)]);
        assert_eq!(p.value(&hungarian(&p)), Some(4.0));
        let (b, _) = bertsekas(&p, 0.1);
        assert_eq!(p.value(&b), Some(4.0));
    }

    #[test]
    fn nobody_takes_a_worthless_object_and_value_rejects_bad_assignments() {
        let p = problem(2, 1, &[(0, 0, -1.0), (1, 0, 0.0)]);
        assert_eq!(greedy(&p), vec![None, None]);
        assert_eq!(hungarian(&p), vec![None, None]);
        assert_eq!(bertsekas(&p, 0.5).0, vec![None, None]);
        let q = problem(2, 1, &[(0, 0, 1.0), (1, 0, 1.0)]);
        assert_eq!(q.value(&vec![Some(0), Some(0)]), None);
        assert_eq!(q.value(&vec![Some(0), None]), Some(1.0));
        assert_eq!(hungarian(&Problem::default()), Vec::<Option<usize>>::new());
    }
}
