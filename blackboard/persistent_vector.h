// PersistentVector<T>: an append-mostly vector whose copies share storage in fixed-size
// chunks, so that copying it costs O(size / kChunk) and changing one element copies one
// chunk. It is what lets the blackboard hand out immutable snapshots cheaply: each commit
// copies the state, changes what the action changed, and publishes the copy.
//
// Thread-safety: a const PersistentVector may be read from many threads. Mutating a copy
// never affects other copies; mutate one object from one thread at a time.
#pragma once

#include <cassert>
#include <cstddef>
#include <memory>
#include <vector>

namespace aex::blackboard {

template <typename T, size_t kChunk = 64>
class PersistentVector {
 public:
  size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }

  const T& operator[](size_t i) const {
    assert(i < size_);
    return (*chunks_[i / kChunk])[i % kChunk];
  }
  const T& back() const { return (*this)[size_ - 1]; }

  void push_back(T value) {
    if (size_ % kChunk == 0) {
      chunks_.push_back(std::make_shared<Chunk>());
      chunks_.back()->reserve(kChunk);
    } else {
      Own(chunks_.size() - 1);
    }
    chunks_.back()->push_back(std::move(value));
    ++size_;
  }

  // The element for writing, its chunk made private to this copy first.
  T& mutable_at(size_t i) {
    assert(i < size_);
    Own(i / kChunk);
    return (*chunks_[i / kChunk])[i % kChunk];
  }

  void set(size_t i, T value) {
    assert(i < size_);
    Own(i / kChunk);
    (*chunks_[i / kChunk])[i % kChunk] = std::move(value);
  }

 private:
  using Chunk = std::vector<T>;

  // Makes chunk c private to this copy before it is written.
  void Own(size_t c) {
    if (chunks_[c].use_count() > 1) chunks_[c] = std::make_shared<Chunk>(*chunks_[c]);
  }

  std::vector<std::shared_ptr<Chunk>> chunks_;
  size_t size_ = 0;
};

}  // namespace aex::blackboard
