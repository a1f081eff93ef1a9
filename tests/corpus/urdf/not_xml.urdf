this is not xml
