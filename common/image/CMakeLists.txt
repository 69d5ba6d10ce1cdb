# camrl_image: JPEG and PNG files through libjpeg-turbo and libpng, into and out of cv::Mat
# (image_codec.h says why not OpenCV's image-file module).
add_library(camrl_image image_codec.cc)
target_link_libraries(camrl_image PUBLIC camrl_status camrl_opencv PRIVATE JPEG::JPEG PNG::PNG)

camrl_add_test(image_codec_test SOURCES image_codec_test.cc
  LIBS camrl_image camrl_data camrl_opencv_codecs LABELS unit)
