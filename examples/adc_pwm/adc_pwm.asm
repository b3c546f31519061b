; =====================================================================
; adc_pwm.asm -- potentiometer on AN0 sets the PWM duty cycle on RC2/CCP1
;                PIC16F877A, 20 MHz crystal (HS)
;
; Loop forever:
;   1. wait the acquisition time, convert AN0 (10 bits, left-justified:
;      ADRESH = result<9:2>, ADRESL<7:6> = result<1:0>);
;   2. duty = the 10-bit result: CCPR1L = ADRESH, CCP1CON<5:4> = result<1:0>;
;   3. PORTB = ADRESH (eight LEDs or a logic analyser show the reading).
;
; A/D (DS39582 section 11), Vref+ = VDD = 5 V, Vref- = VSS:
;   result = floor(Vin / 5 V * 1024), at most 1023 (4.88 mV per step)
;   TAD = 32 Tosc = 1.6 us (ADCS = 10, the shortest allowed at 20 MHz)
;   conversion = 12 TAD = 19.2 us; acquisition >= 19.72 us (Eq. 11-1)
;   -> one loop takes about 25 + 19.2 + 3 = ~47 us (~21,000 readings/s)
;
; PWM (DS39582 section 8.3), Timer2 prescaler 1, PR2 = 0xFF:
;   period = (PR2 + 1) * 4 * Tosc * 1 = 256 * 200 ns = 51.2 us (19.53 kHz)
;   duty   = (CCPR1L:CCP1CON<5:4>) * Tosc = result * 50 ns, 0 .. 51.15 us
;   resolution = log2(Fosc / Fpwm) = log2(1024) = 10 bits, so the whole
;   A/D result is used: duty / period = result / 1024 (0 V -> always low,
;   5 V -> 1023/1024 high).
;
; Pins
;   RA0/AN0 <- potentiometer wiper (between VSS and VDD)
;   RC2/CCP1 -> PWM output (LED, motor driver, RC filter ...)
;   RB0-RB7 -> ADRESH
; =====================================================================

        list    p=16f877a
        #include <p16f877a.inc>
        errorlevel -302         ; "register not in bank 0" (TRISx, PR2, ADCON1, ADRESL)

        __CONFIG _HS_OSC & _WDT_OFF & _PWRTE_OFF & _BODEN_OFF & _LVP_OFF & _CP_OFF & _CPD_OFF & _DEBUG_OFF & _WRT_OFF

; ---------------------------------------------------------------------
; RAM (bank 0)
; ---------------------------------------------------------------------
        cblock  0x20
        dcount                  ; delay loop counter
        lowbits                 ; result<1:0> moved to bits 5:4
        endc

        org     0x0000
        goto    main

        org     0x0005          ; past the interrupt vector (not used here)
; ---------------------------------------------------------------------
; Set-up
; ---------------------------------------------------------------------
main:
        clrf    PORTB
        clrf    CCPR1L          ; duty 0 until the first reading
        bsf     STATUS,RP0      ; bank 1
        clrf    TRISB           ; PORTB: all outputs
        bcf     TRISC,2         ; RC2/CCP1: output
        movlw   0xFF
        movwf   PR2             ; PWM period 256 Tcy
        ; ADCON1: ADFM = 0 (left-justified), ADCS2 = 0,
        ; PCFG3:0 = 1110 (AN0 analog, all other pins digital, Vref = VDD/VSS)
        movlw   b'00001110'
        movwf   ADCON1
        bcf     STATUS,RP0      ; bank 0

        movlw   b'00000100'     ; T2CON: postscale 1:1, TMR2ON, prescale 1:1
        movwf   T2CON
        movlw   b'00001100'     ; CCP1CON: PWM mode, duty LSBs 00
        movwf   CCP1CON
        ; ADCON0: ADCS1:0 = 10 (Fosc/32), CHS = 000 (AN0), GO = 0, ADON = 1
        movlw   b'10000001'
        movwf   ADCON0

; ---------------------------------------------------------------------
; Main loop
; ---------------------------------------------------------------------
loop:
        call    acq_delay       ; hold capacitor charges (>= 19.72 us)
        bsf     ADCON0,GO       ; start the conversion
wait_adc:
        btfsc   ADCON0,GO       ; GO/DONE clears when the result is ready
        goto    wait_adc

        ; low two bits: ADRESL<7:6> -> CCP1CON<5:4>, mode bits 1100
        bsf     STATUS,RP0
        movf    ADRESL,w        ; bank 1: result<1:0> in bits 7:6
        bcf     STATUS,RP0
        movwf   lowbits
        rrf     lowbits,f       ; bits 7:6 -> 6:5 (C shifts into bit 7)
        rrf     lowbits,w       ; bits 6:5 -> 5:4
        andlw   b'00110000'     ; keep DC1B1:DC1B0 (drops whatever C brought in)
        iorlw   b'00001100'     ; PWM mode
        movwf   CCP1CON         ; CCP1CON<5:4> = result<1:0>

        movf    ADRESH,w        ; result<9:2>
        movwf   CCPR1L          ; duty high 8 bits (latched at the next period)
        movwf   PORTB           ; show the 8-bit reading
        goto    loop

; ---------------------------------------------------------------------
; acq_delay: 25 us at 20 MHz (the A/D needs 19.72 us after a conversion
; or a channel change before the next GO).
;   call 2 + movlw 1 + movwf 1 + loop 40 * 3 - 1 + return 2 = 125 Tcy = 25 us
; ---------------------------------------------------------------------
acq_delay:
        movlw   .40
        movwf   dcount
acq_loop:
        decfsz  dcount,f        ; 1 cycle (2 on the last pass)
        goto    acq_loop        ; 2 cycles
        return

        end
