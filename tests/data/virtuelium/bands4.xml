<wavelengths>
  <entry wavelength="400"/>
  <entry wavelength="500"/>
  <entry wavelength="600"/>
  <entry wavelength="700"/>
</wavelengths>
