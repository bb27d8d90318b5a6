// How likely a model's inliers are to be chance, a-contrario (Moisan and
// Stival 2004; OpenMVG's AC-RANSAC): the number of false alarms (NFA) of k
// inliers among n matches is the number of ways a model could have been
// drawn and fitted to random matches, times the probability that all k
// fall within the threshold by chance:
//   NFA = (n - s) C(n, k) C(k, s) p^(k - s),
// s the model's sample size and p the chance that a random match lies
// within the threshold of the model. A real relation has NFA far below 1.
// p is what makes an inlier count mean the same at any resolution: a 4 px
// band around an epipolar line covers 4.8 times more of a 640 px image
// than of a 3072 px one, so the same count of chance inliers is 4.8 times
// likelier there.
#pragma once

namespace vantage {

// Natural log of the NFA; n >= k >= s > 0 and 0 < p < 1.
double LogFalseAlarms(int n, int k, int sample_size, double p);

// Chance that a random point of a width x height image lies within
// `threshold_px` of a given line: the band's area over the image's, the
// line taken as long as the diagonal (an upper bound, so conservative).
double EpipolarChance(double threshold_px, double width, double height);

// Chance that a random point lies within `threshold_px` of a given point.
double PointChance(double threshold_px, double width, double height);

}  // namespace vantage
