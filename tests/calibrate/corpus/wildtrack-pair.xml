<?xml version="1.0"?>
<opencv_storage>
<camera_matrix type_id="opencv-matrix">
  <rows>3</rows>
  <cols>3</cols>
  <dt>d</dt>
  <data>
    1.7435e+03 0. 9.3443e+02 0. 1.7356e+03 4.4408e+02 0. 0. 1.</data></camera_matrix>
<distortion_coefficients type_id="opencv-matrix">
  <rows>1</rows>
  <cols>5</cols>
  <dt>d</dt>
  <data>
    -0.3 0.1 0. 0. 0.</data></distortion_coefficients>
</opencv_storage>

--8<--
<?xml version="1.0"?>
<opencv_storage>
<rvec>1.759 0.467 -0.331</rvec>
<tvec>-525.894 45.407 986.723</tvec>
</opencv_storage>
