# common/tb: TensorBoard event files (camrl_tb: protobuf only, no OpenCV) and
# `camrl plot` (camrl_plot_cli: training curves from metrics.csv, drawn with OpenCV).
add_library(camrl_tb tb_writer.cc csv_tail.cc)
target_link_libraries(camrl_tb PUBLIC camrl_status PRIVATE camrl_proto_tb_event)

add_library(camrl_plot plot.cc)
target_link_libraries(camrl_plot PUBLIC camrl_status PRIVATE camrl_opencv)

add_library(camrl_plot_cli plot_command.cc)
target_link_libraries(camrl_plot_cli PUBLIC camrl_cli_base PRIVATE camrl_plot)

# Test support only: event files read back to the wire and compared with a run's CSVs.
add_library(camrl_tb_event_check event_file_check.cc)
target_link_libraries(camrl_tb_event_check PUBLIC camrl_status PRIVATE camrl_tb camrl_proto_tb_event)

camrl_add_test(tb_writer_test SOURCES tb_writer_test.cc
               LIBS camrl_tb camrl_tb_event_check camrl_proto_tb_event LABELS tb)
camrl_add_test(plot_test SOURCES plot_test.cc LIBS camrl_plot camrl_opencv LABELS tb)
camrl_add_test(csv_tail_test SOURCES csv_tail_test.cc LIBS camrl_tb LABELS tb)
