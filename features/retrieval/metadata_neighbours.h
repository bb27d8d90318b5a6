// Candidate pairs from what the photos say about themselves: GPS positions
// and sequences (numbered file names, capture times). They only ever add
// candidates for verification, never remove one: EXIF GPS is often
// rounded to an arc second (~30 m) or off by tens of metres, and a
// numbering or a clock says nothing about what two photos see.
//
// Images are indices into the caller's list; pairs come back as (i, j)
// with i < j, sorted, without duplicates.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace vantage {

using IndexPairs = std::vector<std::pair<int, int>>;

struct GpsPosition {
  double latitude_deg = 0;   // north positive
  double longitude_deg = 0;  // east positive
};

// Each image with a position and its `k` nearest others by ground distance
// (altitude left out: a phone's is off by tens of metres). Rounded
// positions tie often; ties go to the image nearest in list order (the
// order photos were named in). Throws std::invalid_argument if k < 1.
IndexPairs GpsNeighbourPairs(
    const std::vector<std::optional<GpsPosition>>& positions, int k);

// Ground distance in metres (equirectangular, exact enough below ~100 km).
double GroundDistanceMeters(const GpsPosition& a, const GpsPosition& b);

// Names that differ only in their last run of digits ("shoot/IMG_0012.JPG",
// "shoot/IMG_0013.JPG") form a numbered series; each image is paired with
// the next `overlap` images of its series in number order, within a run
// where the numbers step regularly: a step more than 3 times the series'
// median step (and more than 1) starts a new run, as when a camera's
// counter jumps between two takes. Throws if overlap < 1.
IndexPairs NameSequencePairs(const std::vector<std::string>& names,
                             int overlap);

// Capture times in seconds (any origin; nullopt if unknown), with a group
// per image (a camera: clocks of two cameras are not comparable). Within a
// group, each image with the next `overlap` in time order, in a run where
// no gap exceeds 3 times the group's median gap and 10 s (a burst's
// median gap of a second must not cut a walk at every pause). Throws if
// overlap < 1 or the sizes differ.
IndexPairs CaptureTimeSequencePairs(
    const std::vector<std::optional<double>>& times_s,
    const std::vector<int>& groups, int overlap);

}  // namespace vantage
