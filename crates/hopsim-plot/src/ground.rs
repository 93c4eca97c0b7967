//! The ground under a run, for the run figures: a staircase of the stance grounds, each level
//! reaching halfway to the feet of its neighbours.

use super::Series;

/// The ground as a series: `feet` are the stances' foot positions and ground heights
/// (`(foot_x, ground)`, in forward order), `x_range` the extent of the run. A level holds from
/// halfway to the previous foot to halfway to the next (the first from `x_range.0`, the last
/// to `x_range.1`); on flat ground it is one line at 0.
pub fn ground_series(feet: &[(f64, f64)], x_range: (f64, f64)) -> Series {
    let mut pts = Vec::with_capacity(2 * feet.len() + 2);
    let level = |i: usize| feet.get(i).map_or(0.0, |f| f.1);
    pts.push((x_range.0, level(0)));
    for i in 1..feet.len() {
        let x = 0.5 * (feet[i - 1].0 + feet[i].0);
        pts.push((x, level(i - 1)));
        pts.push((x, level(i)));
    }
    pts.push((x_range.1, feet.last().map_or(0.0, |f| f.1)));
    Series::line("ground", pts).with_color((110, 80, 50))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_staircase_between_the_feet() {
        let s = ground_series(&[(1.0, 0.0), (3.0, -0.1), (5.0, -0.1)], (0.0, 6.0));
        assert_eq!(
            s.points,
            vec![
                (0.0, 0.0),
                (2.0, 0.0),
                (2.0, -0.1),
                (4.0, -0.1),
                (4.0, -0.1),
                (6.0, -0.1)
            ]
        );
        assert_eq!(
            ground_series(&[], (0.0, 2.0)).points,
            vec![(0.0, 0.0), (2.0, 0.0)]
        );
    }
}
