//! The bounded cache each stage keeps: the last few values by key, least recently used
//! dropped first.

use crate::error::{Error, Result};

/// A small cache holding the last `capacity` values by key, least recently used dropped
/// first. Keys are compared with `==`; a stage keeps a dozen entries, so a linear scan is
/// cheaper than hashing its floating-point keys.
#[derive(Debug)]
pub struct Recent<K, V> {
    entries: Vec<(K, V)>,
    capacity: usize,
}

impl<K, V> Recent<K, V> {
    /// An empty cache keeping at most `capacity` values (at least one).
    pub fn with_capacity(capacity: usize) -> Self {
        Recent {
            entries: Vec::new(),
            capacity: capacity.max(1),
        }
    }

    /// Number of values held.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// Whether nothing is held.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }
}

impl<K: PartialEq, V: Clone> Recent<K, V> {
    /// The value for `key`, marked as just used.
    pub fn get(&mut self, key: &K) -> Option<V> {
        let k = self.entries.iter().position(|(k, _)| k == key)?;
        let entry = self.entries.remove(k);
        let value = entry.1.clone();
        self.entries.push(entry);
        Some(value)
    }

    /// Hold `value` for `key`, dropping the least recently used value when full.
    pub fn insert(&mut self, key: K, value: V) {
        if let Some(k) = self.entries.iter().position(|(k, _)| *k == key) {
            self.entries.remove(k);
        }
        if self.entries.len() >= self.capacity {
            self.entries.remove(0);
        }
        self.entries.push((key, value));
    }

    /// The value for `key`, made (and held) if it is not there; a failure holds nothing.
    pub fn get_or_try(&mut self, key: K, make: impl FnOnce() -> Result<V>) -> Result<V> {
        if let Some(value) = self.get(&key) {
            return Ok(value);
        }
        let value = make()?;
        self.insert(key, value.clone());
        Ok(value)
    }
}

impl<K: PartialEq + Clone, V: Clone> Recent<K, V> {
    /// The values for `keys`, in order: the held ones reused, the missing ones made together by
    /// `make` (given their positions in `keys`, returning their values in that order) and held.
    /// A failure holds nothing.
    pub fn get_many_or_try(
        &mut self,
        keys: &[K],
        make: impl FnOnce(&[usize]) -> Result<Vec<V>>,
    ) -> Result<Vec<V>> {
        let mut values: Vec<Option<V>> = keys.iter().map(|k| self.get(k)).collect();
        let missing: Vec<usize> = (0..keys.len()).filter(|&k| values[k].is_none()).collect();
        if missing.is_empty() {
            return Ok(values.into_iter().flatten().collect());
        }
        let made = make(&missing)?;
        let count = made.len();
        for (&k, value) in missing.iter().zip(made) {
            self.insert(keys[k].clone(), value.clone());
            values[k] = Some(value);
        }
        values
            .into_iter()
            .collect::<Option<Vec<V>>>()
            .ok_or_else(|| {
                Error::invalid(
                    "values made for a stage cache",
                    count,
                    &format!("one per missing key, {}", missing.len()),
                )
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::Error;

    #[test]
    fn the_least_recently_used_value_is_dropped_first() {
        let mut cache = Recent::with_capacity(2);
        cache.insert(1, "one");
        cache.insert(2, "two");
        assert_eq!(cache.get(&1), Some("one"));
        cache.insert(3, "three");
        assert_eq!(cache.get(&2), None, "2 was used least recently");
        assert_eq!(cache.get(&1), Some("one"));
        assert_eq!(cache.get(&3), Some("three"));
        assert_eq!(cache.len(), 2);
    }

    #[test]
    fn values_are_made_once_and_failures_are_not_held() {
        let mut cache = Recent::with_capacity(4);
        let mut made = 0;
        for _ in 0..3 {
            let value = cache.get_or_try("k", || {
                made += 1;
                Ok(5)
            });
            assert_eq!(value.ok(), Some(5));
        }
        assert_eq!(made, 1);
        let failed = cache.get_or_try("bad", || Err::<i32, _>(Error::Cancelled));
        assert!(failed.is_err());
        assert_eq!(cache.get(&"bad"), None);
    }

    #[test]
    fn only_missing_values_are_made_together_and_in_order() {
        let mut cache = Recent::with_capacity(8);
        cache.insert(2, 20);
        let mut asked = Vec::new();
        let values = cache.get_many_or_try(&[1, 2, 3], |missing| {
            asked = missing.to_vec();
            Ok(missing.iter().map(|&k| 100 + k).collect())
        });
        assert_eq!(values.ok(), Some(vec![100, 20, 102]));
        assert_eq!(asked, [0, 2], "positions of the missing keys");
        assert_eq!(cache.get(&3), Some(102));
        let all_held = cache.get_many_or_try(&[3, 1], |_| Err(Error::Cancelled));
        assert_eq!(all_held.ok(), Some(vec![102, 100]), "nothing made");
        let short = cache.get_many_or_try(&[4, 5], |_| Ok(vec![1]));
        assert!(short.is_err(), "a value short is an error");
    }
}
