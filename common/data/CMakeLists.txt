# camrl_data: the HPID loader, the synthetic data generator and the contact sheet. OpenCV
# stays inside (PRIVATE): users see only plain byte buffers.
add_library(camrl_data dataset.cc hpid_names.cc synth.cc contact_sheet.cc)
target_link_libraries(camrl_data PUBLIC camrl_status PRIVATE camrl_image camrl_opencv Threads::Threads)

camrl_add_test(dataset_test SOURCES dataset_test.cc LIBS camrl_data camrl_opencv_codecs)
camrl_add_test(synth_test SOURCES synth_test.cc LIBS camrl_data)
