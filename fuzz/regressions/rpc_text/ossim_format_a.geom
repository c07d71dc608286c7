type: ossimPleiadesModel
polynomial_format: A
