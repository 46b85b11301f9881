#pragma once
// A candidate pair of the broad phase, as the fused contact path hands it
// to a contact law (FusedContactBatch::pairs).
namespace sqdem::contact {

struct CandidatePair {
  int i = 0, j = 0;  // particle indices, i < j
};

}  // namespace sqdem::contact
