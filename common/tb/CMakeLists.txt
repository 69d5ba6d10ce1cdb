# common/tb: TensorBoard event files (camrl_tb: protobuf only, no OpenCV) and the CSV tail
# the learner and the run supervisor read metrics back with.
add_library(camrl_tb tb_writer.cc csv_tail.cc)
target_link_libraries(camrl_tb PUBLIC camrl_status PRIVATE camrl_proto_tb_event)

# Test support only: event files read back to the wire and compared with a run's CSVs.
add_library(camrl_tb_event_check event_file_check.cc)
target_link_libraries(camrl_tb_event_check PUBLIC camrl_status PRIVATE camrl_tb camrl_proto_tb_event)

camrl_add_test(tb_writer_test SOURCES tb_writer_test.cc
               LIBS camrl_tb camrl_tb_event_check camrl_proto_tb_event LABELS tb)
camrl_add_test(csv_tail_test SOURCES csv_tail_test.cc LIBS camrl_tb LABELS tb)
