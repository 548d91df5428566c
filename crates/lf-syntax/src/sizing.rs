//! Lists kept for as long as a file's parse or analysis lives, at their exact size.
//!
//! A list grown by pushing holds up to twice the room it uses, and `shrink_to_fit` does not
//! give it back under the allocator `lfc` ships with: mimalloc keeps a block in place when it
//! shrinks to at least half its size. A 10 MB file's occurrences held ~65 MB of such room.

/// `items` in a list of exactly its length, moved there when the room left over is more than
/// an eighth (the move costs a copy of the items, never a clone).
pub fn exact<T>(mut items: Vec<T>) -> Vec<T> {
    if items.capacity() - items.len() <= items.len() / 8 {
        return items;
    }
    let mut exact = Vec::with_capacity(items.len());
    exact.append(&mut items);
    exact
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_list_with_room_to_spare_is_moved_to_one_of_its_size() {
        let mut grown: Vec<String> = Vec::with_capacity(100);
        grown.extend((0..40).map(|i| i.to_string()));
        let exact = super::exact(grown.clone());
        assert_eq!(exact, grown);
        assert_eq!(exact.capacity(), 40);
        let tight: Vec<u8> = Vec::with_capacity(9);
        let tight = super::exact({
            let mut t = tight;
            t.extend([1, 2, 3, 4, 5, 6, 7, 8]);
            t
        });
        assert_eq!(tight.capacity(), 9, "an eighth of room or less stays");
        assert!(super::exact(Vec::<u8>::with_capacity(16)).capacity() == 0);
    }
}
