//! The bounded cache each stage keeps: the last few values by key, least recently used
//! dropped first.

use crate::error::Result;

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
}
