// How well a contact head (ml/contact_head.h) agrees with the height/speed
// rule of motion/contacts.h. Torch-free (training reports carry it).
#pragma once

#include <cstdint>
#include <string>

namespace ainb::ml {

// Per (frame, slot) of the frames measured: the head's contact (probability
// >= 0.5) against the rule's.
struct ContactAgreement {
  double accuracy = 0.0;                   // over all frames and slots
  double slot_accuracy[4] = {0, 0, 0, 0};  // motion::FootJointSlot order
  // The rule's share of (frame, slot) pairs in contact: always guessing the
  // majority scores max(share, 1 - share).
  double contact_share = 0.0;
  double precision = 0.0, recall = 0.0;    // of the head's contacts against the rule's
  int64_t frames = 0;
};
// "accuracy 93.1% (the rule has 41.2% of foot-frames in contact; precision
// 90.3%, recall 94.0%; N frames)", for model cards and reports.
std::string ContactAgreementText(const ContactAgreement& a);

}  // namespace ainb::ml
