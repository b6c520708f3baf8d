// SPDX-License-Identifier: Apache-2.0
// Prints where the raw data of every dataset of an HDF5 file lies, one
// "OFFSET LENGTH" line per chunk (or contiguous block), sorted by offset.
// Everything else in the file is metadata (superblock, object headers,
// attributes, B-trees, heaps, free space, the job store's checksum trailer):
// the fault-injection bench (scripts/check/fault_injection.sh, section 4)
// flips bits there, where HDF5's fletcher32 does not look.
//
//   h5_raw_ranges FILE.h5
//
// Exit 0; 1 with a message when the file cannot be opened as HDF5.
#include <hdf5.h>

#include <algorithm>
#include <cstdio>
#include <utility>
#include <vector>

namespace {

using Ranges = std::vector<std::pair<haddr_t, hsize_t>>;

herr_t add_dataset(hid_t group, const char* name, const H5L_info_t*, void* data) {
  Ranges& ranges = *static_cast<Ranges*>(data);
  const hid_t set = H5Dopen2(group, name, H5P_DEFAULT);
  if (set < 0) return 0;  // not a dataset (the job files have none but datasets)
  const hid_t plist = H5Dget_create_plist(set);
  const H5D_layout_t layout = H5Pget_layout(plist);
  if (layout == H5D_CHUNKED) {
    const hid_t space = H5Dget_space(set);  // (HDF5 1.10 refuses H5S_ALL here)
    hsize_t chunks = 0;
    H5Dget_num_chunks(set, space, &chunks);
    for (hsize_t i = 0; i < chunks; ++i) {
      hsize_t offset[8] = {0};
      unsigned filter_mask = 0;
      haddr_t address = HADDR_UNDEF;
      hsize_t size = 0;
      if (H5Dget_chunk_info(set, space, i, offset, &filter_mask, &address, &size) >= 0 && address != HADDR_UNDEF)
        ranges.push_back({address, size});
    }
    H5Sclose(space);
  } else if (layout == H5D_CONTIGUOUS) {
    const haddr_t address = H5Dget_offset(set);
    if (address != HADDR_UNDEF) ranges.push_back({address, H5Dget_storage_size(set)});
  }  // compact: the data sits in the object header, which is metadata
  H5Pclose(plist);
  H5Dclose(set);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: h5_raw_ranges FILE.h5\n");
    return 2;
  }
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const hid_t file = H5Fopen(argv[1], H5F_ACC_RDONLY, H5P_DEFAULT);
  if (file < 0) {
    std::fprintf(stderr, "h5_raw_ranges: %s: cannot open as HDF5\n", argv[1]);
    return 1;
  }
  Ranges ranges;
  hsize_t index = 0;
  H5Literate(file, H5_INDEX_NAME, H5_ITER_INC, &index, add_dataset, &ranges);
  H5Fclose(file);
  std::sort(ranges.begin(), ranges.end());
  for (const auto& [address, size] : ranges)
    std::printf("%llu %llu\n", static_cast<unsigned long long>(address), static_cast<unsigned long long>(size));
  return 0;
}
