#include "features/extraction/parallel_extraction.h"

#include <algorithm>
#include <condition_variable>
#include <exception>
#include <map>
#include <mutex>
#include <new>
#include <opencv2/core.hpp>
#include <stdexcept>
#include <thread>
#include <utility>

#include "features/extraction/image_usability.h"
#include "io/images/image_mask.h"
#include "pipeline/base/error.h"
#include "pipeline/base/parallel_for.h"

namespace vantage {
namespace {

// A finished task: its result, or the exception of a bug (or of a bad
// mask, which stops the run too), rethrown on the
// calling thread when its turn comes.
struct Finished {
  ExtractionResult result;
  std::exception_ptr bug;
};

Finished ReadAndExtract(const std::string& path, const std::string& mask_path,
                        const SiftOptions& options) {
  Finished done;
  ExtractionResult& result = done.result;
  try {
    // The decoded image is released when this scope ends, before the
    // result is queued: a worker holds at most one.
    const cv::Mat image = ReadImage(path, &result.info);
    cv::Mat keep;
    if (!mask_path.empty()) {
      try {
        keep = ReadImageMask(mask_path, image.cols, image.rows, path);
      } catch (const InputError&) {
        done.bug = std::current_exception();  // stops the run (see header)
        return done;
      }
    }
    result.features = ExtractSift(image, options, keep);
    result.contrast = GreyContrast(image);
  } catch (const InputError& e) {
    result.error = e.what();
  } catch (const cv::Exception& e) {  // e.g. too large to allocate
    result.error = path + ": OpenCV: " + e.err;
  } catch (const std::bad_alloc&) {
    result.error = path + ": out of memory";
  } catch (...) {
    done.bug = std::current_exception();
  }
  if (!result.ok()) {
    result.info = ImageInfo();
    result.features = ImageFeatures();
  }
  return done;
}

// State shared by the workers and the delivering (calling) thread.
struct Shared {
  std::mutex mutex;
  std::condition_variable can_start;  // a worker waits for window space
  std::condition_variable finished;   // the caller waits for next_delivery
  size_t next_start = 0;
  size_t next_delivery = 0;
  bool stop = false;
  std::map<size_t, Finished> done;  // finished, not yet delivered
};

// Stops and joins the workers however the caller leaves, so that an
// exception from on_done never leaves threads behind.
class Workers {
 public:
  explicit Workers(Shared* shared) : shared_(shared) {}
  ~Workers() {
    {
      std::lock_guard<std::mutex> lock(shared_->mutex);
      shared_->stop = true;
    }
    shared_->can_start.notify_all();
    for (std::thread& thread : threads_) thread.join();
  }
  template <typename F>
  void Start(size_t count, F body) {
    for (size_t i = 0; i < count; ++i) threads_.emplace_back(body);
  }

 private:
  Shared* shared_;
  std::vector<std::thread> threads_;
};

}  // namespace

void ExtractImagesInParallel(
    const std::vector<std::string>& paths, const SiftOptions& options,
    int num_threads,
    const std::function<void(size_t index, ExtractionResult result)>& on_done) {
  ExtractImagesInParallel(paths, {}, options, num_threads, on_done);
}

void ExtractImagesInParallel(
    const std::vector<std::string>& paths,
    const std::vector<std::string>& mask_paths, const SiftOptions& options,
    int num_threads,
    const std::function<void(size_t index, ExtractionResult result)>& on_done) {
  if (!mask_paths.empty() && mask_paths.size() != paths.size()) {
    throw std::invalid_argument(
        "ExtractImagesInParallel: one mask path per image");
  }
  const std::string problem = options.Check();
  if (!problem.empty()) throw InputError("invalid SIFT options: " + problem);
  if (paths.empty()) return;
  const size_t threads =
      static_cast<size_t>(ThreadsFor(num_threads, paths.size()));
  // A worker may start image i only while i < next_delivery + window, so at
  // most `window` results are ever held back waiting for a slow image.
  const size_t window = 2 * threads;

  Shared shared;
  auto work = [&] {
    while (true) {
      size_t index = 0;
      {
        std::unique_lock<std::mutex> lock(shared.mutex);
        shared.can_start.wait(lock, [&] {
          return shared.stop || shared.next_start >= paths.size() ||
                 shared.next_start < shared.next_delivery + window;
        });
        if (shared.stop || shared.next_start >= paths.size()) return;
        index = shared.next_start++;
      }
      Finished done = ReadAndExtract(
          paths[index], mask_paths.empty() ? std::string() : mask_paths[index],
          options);
      {
        std::lock_guard<std::mutex> lock(shared.mutex);
        shared.done.emplace(index, std::move(done));
      }
      shared.finished.notify_one();
    }
  };

  Workers workers(&shared);
  workers.Start(threads, work);
  for (size_t index = 0; index < paths.size(); ++index) {
    Finished done;
    {
      std::unique_lock<std::mutex> lock(shared.mutex);
      shared.finished.wait(lock, [&] { return shared.done.count(index) > 0; });
      auto it = shared.done.find(index);
      done = std::move(it->second);
      shared.done.erase(it);
    }
    if (done.bug) std::rethrow_exception(done.bug);
    on_done(index, std::move(done.result));
    {
      std::lock_guard<std::mutex> lock(shared.mutex);
      shared.next_delivery = index + 1;
    }
    shared.can_start.notify_all();
  }
}

}  // namespace vantage
