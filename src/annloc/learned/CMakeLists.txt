# The learned localizers: scan networks and their encodings, responsible
# networks and ensembles, the sequence vote, the range-profile check, room
# classifiers, steering networks, occupancy mapping at known poses, error
# statistics. No file I/O (io/ reads and writes their files).
set(LEARNED_TEST_DEPS annloc::io)
annloc_layer(NAME learned
  SRCS metrics.cc scan_net.cc responsible_nets.cc sequence_vote.cc range_profile_nets.cc
       building.cc log_evaluation.cc scan_sets.cc
       room_classifier.cc steering_net.cc known_pose_mapper.cc localization_model.cc
       selection.cc room_search.cc kidnap_response.cc occlusion_augment.cc
  DEPS annloc::nn annloc::localization annloc::planning nlohmann_json::nlohmann_json
  TESTS metrics_test.cc scan_net_test.cc responsible_nets_test.cc sequence_vote_test.cc
        range_profile_nets_test.cc steering_net_test.cc building_test.cc
        known_pose_mapper_test.cc log_evaluation_test.cc scan_sets_test.cc
        selection_test.cc room_search_test.cc room_classifier_test.cc kidnap_response_test.cc
        occlusion_augment_test.cc
  TEST_DEPS ${LEARNED_TEST_DEPS})
