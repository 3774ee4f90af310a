//! Order statistics of a sample (nearest-rank percentiles, so every value is an observed one).

/// The q-quantile by nearest rank: the ceil(q n)-th smallest (q in [0, 1]); None if empty.
pub fn quantile(values: &[f64], q: f64) -> Option<f64> {
    if values.is_empty() {
        return None;
    }
    let mut v: Vec<f64> = values.to_vec();
    v.sort_by(f64::total_cmp);
    let rank = ((q.clamp(0.0, 1.0) * v.len() as f64).ceil() as usize).clamp(1, v.len());
    Some(v[rank - 1])
}

pub fn median(values: &[f64]) -> Option<f64> {
    quantile(values, 0.5)
}

pub fn mean(values: &[f64]) -> Option<f64> {
    (!values.is_empty()).then(|| values.iter().sum::<f64>() / values.len() as f64)
}

pub fn max(values: &[f64]) -> Option<f64> {
    quantile(values, 1.0)
}

#[cfg(test)]
mod tests {
    #[test]
    fn nearest_rank() {
        let v = [5.0, 1.0, 3.0, 2.0, 4.0];
        assert_eq!(super::median(&v), Some(3.0));
        assert_eq!(super::quantile(&v, 0.9), Some(5.0));
        assert_eq!(super::max(&[]), None);
    }
}
